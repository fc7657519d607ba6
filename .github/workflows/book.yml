# CI and publishing. The test job runs what .ci/run runs (the README's install and tests, the
# strict build, the LaTeX sources of the PDF edition, the site check, the README's ledger); the
# deploy job builds the site, the student edition and the PDF and publishes them to GitHub Pages
# on a release tag (v*). The repository the site links to is the one this workflow runs in
# (FES_REPOSITORY_URL), so a fork publishes its own site without editing a file.
name: book

on:
  push:
    branches: [main]
    tags: ["v*"]
  pull_request:
  workflow_dispatch:

permissions:
  contents: read

concurrency:
  group: book-${{ github.ref }}
  cancel-in-progress: true

env:
  FES_REPOSITORY_URL: ${{ github.server_url }}/${{ github.repository }}
  FES_REPOSITORY_BRANCH: ${{ github.ref_name }}
  PYTHONUNBUFFERED: "1"

jobs:
  test:
    runs-on: ubuntu-24.04
    timeout-minutes: 30
    steps:
      - uses: actions/checkout@v4.2.2
      - uses: actions/setup-python@v5.6.0
        with:
          python-version: "3.11"
          cache: pip
          cache-dependency-path: requirements.txt
      - name: Install (the README's install)
        run: pip install -r requirements.txt
      - name: Tests (the README's test command)
        run: pytest
      - name: Build the book, warnings as errors
        run: jupyter-book build . -W --keep-going
      - name: The LaTeX sources of the PDF edition build
        run: jupyter-book build . --builder latex -W --keep-going
      - name: Site check in headless Chrome
        run: python tools/site_check.py --chromium "$(command -v google-chrome || command -v chromium)"
      - name: The README's ledger matches the build
        run: python tools/readme_ledger.py --check

  deploy:
    if: startsWith(github.ref, 'refs/tags/v')
    needs: test
    runs-on: ubuntu-24.04
    timeout-minutes: 40
    permissions:
      contents: read
      pages: write
      id-token: write
    environment:
      name: github-pages
      url: ${{ steps.deployment.outputs.page_url }}
    steps:
      - uses: actions/checkout@v4.2.2
      - uses: actions/setup-python@v5.6.0
        with:
          python-version: "3.11"
          cache: pip
          cache-dependency-path: requirements.txt
      - name: Install, and Debian's TeX Live for the PDF
        run: |
          pip install -r requirements.txt
          sudo apt-get update -qq
          sudo apt-get install -y -qq latexmk texlive-latex-recommended texlive-latex-extra \
            texlive-fonts-recommended texlive-xetex fonts-freefont-otf
      - name: Build the site
        run: jupyter-book build . -W --keep-going
      - name: Build the student edition (no solutions)
        run: FES_EDITION=student jupyter-book build . -W --keep-going --path-output _build/student
      - name: Build the PDF edition
        run: jupyter-book build . --builder pdflatex
      - name: Assemble the site, the student edition and the PDF
        run: |
          mkdir -p _site
          cp -r _build/html/. _site/
          cp -r _build/student/_build/html _site/student
          cp _build/latex/*.pdf _site/fes-book.pdf
      - uses: actions/upload-pages-artifact@v3.0.1
        with:
          path: _site
      - id: deployment
        uses: actions/deploy-pages@v4.0.5
