# Table of contents. A chapter appears here only once it has content.
format: jb-book
root: book/index
parts:
  - caption: The thesis, chapter by chapter
    chapters:
      - file: book/ch01_introduction
      - file: book/ch02_background
      - file: book/ch03_model
      - file: book/ch03_identification
      - file: book/ch04_design
      - file: book/ch04_robustness
      - file: book/ch04_explore
      - file: book/ch05_simulation
      - file: book/ch05_experiments
      - file: book/ch06_conclusions
  - caption: Appendices
    chapters:
      - file: book/appA_reconstruction
      - file: book/appB_own_rig
  - caption: Reproduction and teaching
    chapters:
      - file: book/ledger
      - file: book/teaching
      - file: book/bibliography
