# CI and publishing. The test job runs the README's install and tests on three processors and two
# Pythons (x86-64 and arm64 Linux, arm64 macOS; 3.11 and 3.13): every pinned value must hold to
# the tolerance its numerics justify on each of them (fes/pins.py), not to the bits of the
# machine that pinned it. Two of them also build the book with warnings as errors and check the
# site, as .ci/run does. The deploy job builds the site, the student edition and the PDF and
# publishes them to GitHub Pages on a release tag (v*). The repository the site links to is the
# one this workflow runs in (FES_REPOSITORY_URL), so a fork publishes its own site without editing
# a file. Actions are pinned by commit, with their version beside; `zizmor --offline` checks this
# file (pip install zizmor).
name: book

on:
  push:
    branches: [main]
    tags: ["v*"]
  pull_request:
  workflow_dispatch:

permissions:
  contents: read  # the tests only read the repository

concurrency:
  group: book-${{ github.ref }}
  cancel-in-progress: true

env:
  FES_REPOSITORY_URL: ${{ github.server_url }}/${{ github.repository }}
  FES_REPOSITORY_BRANCH: ${{ github.ref_name }}
  PYTHONUNBUFFERED: "1"

jobs:
  test:
    name: tests (${{ matrix.os }}, Python ${{ matrix.python }})
    runs-on: ${{ matrix.os }}
    timeout-minutes: 40
    strategy:
      fail-fast: false
      matrix:
        os: [ubuntu-24.04, ubuntu-24.04-arm, macos-14]
        python: ["3.11", "3.13"]
        include:
          - os: ubuntu-24.04
            python: "3.11"
            book: true
          - os: macos-14
            python: "3.13"
            book: true
    steps:
      - uses: actions/checkout@11bd71901bbe5b1630ceea73d27597364c9af683  # v4.2.2
        with:
          persist-credentials: false
      - uses: actions/setup-python@a26af69be951a213d495a4c3e4e4022e16d87065  # v5.6.0
        with:
          python-version: ${{ matrix.python }}
      - name: Install (the README's install)
        run: pip install -r requirements.txt
      - name: Tests (the README's test command)
        run: pytest
      - name: Build the book, warnings as errors
        if: matrix.book
        run: jupyter-book build . -W --keep-going
      - name: The LaTeX sources of the PDF edition build
        if: matrix.book
        run: jupyter-book build . --builder latex -W --keep-going
      - name: Site check in headless Chrome
        if: matrix.book && runner.os == 'Linux'
        run: python tools/site_check.py --chromium "$(command -v google-chrome || command -v chromium)"
      - name: The README's ledger matches the build
        if: matrix.book
        run: python tools/readme_ledger.py --check

  deploy:
    if: startsWith(github.ref, 'refs/tags/v')
    needs: test
    runs-on: ubuntu-24.04
    timeout-minutes: 40
    permissions:
      contents: read  # the sources to build
      pages: write  # publish to GitHub Pages
      id-token: write  # the OIDC token deploy-pages verifies
    environment:
      name: github-pages
      url: ${{ steps.deployment.outputs.page_url }}
    steps:
      - uses: actions/checkout@11bd71901bbe5b1630ceea73d27597364c9af683  # v4.2.2
        with:
          persist-credentials: false
      # No dependency cache in the job that publishes: a cache written by another run could
      # change what is published.
      - uses: actions/setup-python@a26af69be951a213d495a4c3e4e4022e16d87065  # v5.6.0
        with:
          python-version: "3.11"
      - name: Install, and Debian's TeX Live for the PDF
        run: |
          pip install -r requirements.txt
          sudo apt-get update -qq
          sudo apt-get install -y -qq latexmk texlive-latex-recommended texlive-latex-extra \
            texlive-fonts-recommended texlive-xetex fonts-freefont-otf
      - name: Build the site
        run: jupyter-book build . -W --keep-going
      - name: Build the student edition (no solutions; its buttons open the branch student)
        run: |
          FES_EDITION=student jupyter-book build . -W --keep-going --path-output _build/student
          python tools/site_check.py --html _build/student/_build/html --student
      - name: Build the PDF edition
        run: jupyter-book build . --builder pdflatex
      - name: Assemble the site, the student edition and the PDF
        run: |
          mkdir -p _site
          cp -r _build/html/. _site/
          cp -r _build/student/_build/html _site/student
          cp _build/latex/*.pdf _site/fes-book.pdf
      - uses: actions/upload-pages-artifact@56afc609e74202658d3ffba0e8f6dda462b719fa  # v3.0.1
        with:
          path: _site
      - id: deployment
        uses: actions/deploy-pages@d6db90164ac5ed86f2b6aed7e0febac5b3c0c03e  # v4.0.5
