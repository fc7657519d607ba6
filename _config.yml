# Jupyter Book 1.x configuration (jupyter-book<2: version 2 needs a network at build time).
# Build: jupyter-book build .        Strict build, as CI runs it: jupyter-book build . -W --keep-going
title: "Ball-screw force excitation: an executable thesis companion"
author: "FES thesis companion contributors, after the MSc thesis of Burak Denizhan"
copyright: "2026, text CC BY 4.0, code MIT"
logo: ""
only_build_toc_files: true
# Virtual environments inside the checkout (python3 -m venv .venv) are excluded by name as well:
# only_build_toc_files alone does not keep Sphinx from reading their files (PITFALLS of Jupyter
# Book 1, upstream issues 1488 and 1918), and "**/.*" does not reach into a hidden folder.
exclude_patterns: [.venv, venv, env, .env, .tox, .nox, "**/site-packages", _build, tools, "book/_static", "**.ipynb_checkpoints", "**/.*", README.md, data, tests, fes, bench, "*.egg-info", LICENSE, CITATION.cff]

execute:
  # Executed notebooks are cached per build inputs: the extension fes.sphinxext points the cache at
  # <fes cache>/notebooks/<stamp of the data folder, the fes sources and the libraries>, so a
  # notebook executes again exactly when its code or one of those inputs changed, and the
  # notebooks that must execute run in parallel, one kernel per core.
  execute_notebooks: cache
  timeout: 600
  allow_errors: false
  stderr_output: show

parse:
  myst_enable_extensions: [amsmath, dollarmath, colon_fence, deflist, substitution]
  myst_dmath_double_inline: true

bibtex_bibfiles:
  - book/references.bib

repository:
  url: https://github.com/fes-thesis-companion/fes-book
  path_to_book: ""
  branch: main

html:
  use_repository_button: true
  use_issues_button: true
  use_edit_page_button: false
  use_multitoc_numbering: false  # chapters are not numbered; false lets Sphinx read in parallel
  home_page_in_navbar: true

launch_buttons:
  # Every chapter gets a Colab and a Binder button (links only: nothing is fetched at build time).
  # A lab with its own hub sets FES_JUPYTERHUB_URL when it builds (fes.sphinxext), so that its
  # private logs stay off public services; a fork's CI sets FES_REPOSITORY_URL from the repository
  # it runs in (.github/workflows/book.yml).
  notebook_interface: jupyterlab
  binderhub_url: "https://mybinder.org"
  colab_url: "https://colab.research.google.com"
  jupyterhub_url: ""

sphinx:
  extra_extensions:
    - sphinx_exercise
    - fes.sphinxext  # inputs stamp, parallel execution, the data banner, _build/ledger.json
  recursive_update: true
  config:
    # An execution error fails the build, not just a report under _build/html/reports/.
    nb_execution_raise_on_error: true
    nb_execution_show_tb: true
    # Markdown a cell displays (the sentences chosen from the numbers) is read as MyST, so that its
    # $math$ is typeset like the page's own.
    nb_render_markdown_format: myst
    numfig: true
    math_numfig: true
    numfig_secnum_depth: 0
    bibtex_reference_style: author_year
    bibtex_default_style: plain
    # MathJax is served with the book (book/_static/mathjax/README.md), so equations render
    # offline; the path is relative to the built site's _static folder.
    html_static_path: ["book/_static"]
    mathjax_path: mathjax/tex-chtml-full.js
    # The live panel of section 4.9 needs a kernel; its output is removed from the page, so
    # the site loads no widget JavaScript from a CDN.
    nb_ipywidgets_js: {}
    # The ledger reads every stage of the pipeline: started first, it computes the longest of
    # them (the lead interval's mu sweeps) while the other kernels draw their pages, instead of
    # alone at the end (fes.sphinxext.execution_order).
    fes_execution_first: [book/ledger]
    html_theme_options:
      use_download_button: true
      use_source_button: true
      use_repository_button: true
      use_issues_button: true
      repository_url: https://github.com/fes-thesis-companion/fes-book
      repository_branch: main
      path_to_docs: ""

latex:
  # The PDF edition: jupyter-book build . --builder pdflatex. XeLaTeX reads the text's Unicode
  # (Greek letters, degrees, arrows) directly; Debian's texlive-xetex and fonts-freefont-otf
  # provide it offline (README, "Editions and downloads").
  latex_engine: xelatex
  use_jupyterbook_latex: false
  latex_documents:
    targetname: fes-book.tex
    # The title page's author, on two lines (LaTeX markup; one line runs off the page).
    author: 'FES thesis companion contributors,\\ after the MSc thesis of Burak Denizhan'
