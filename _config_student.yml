# Student edition: _config.yml without the exercises' solutions.  GENERATED from
# _config.yml by `python tools/student_config.py`; do not edit.
# Build:  jupyter-book build . --config _config_student.yml --path-output _build_student
title: "THz meets untrusted UAV relaying: a teaching book (student edition)"  # student
author: The thzuur_lib developers
copyright: "2026"
logo: ""
only_build_toc_files: true
exclude_patterns: [_build, _build_student, "**.ipynb_checkpoints", "**/README.md", README.md, .github, .pytest_cache, .hypothesis, .cache, benchmarks, tests, "*.egg-info", venv, .venv]

execute:
  # No stale page: jupyter-cache keys a page on its code only, and Sphinx
  # re-reads only changed pages, so alone neither `cache` nor `force` re-runs
  # a page after a change to thzuur_lib.  book/_ext/library_hash.py adds the
  # library's source hash to both keys (a config value and a hidden cell), so
  # such a change re-executes every chapter, while prose edits and the student
  # edition still reuse the cache (`force` would re-run every page re-read).
  # Shown by tests/test_fresh_pages.py.
  execute_notebooks: cache
  cache: _build/.jupyter_cache  # student: reuse the main build's executions
  timeout: 1800
  allow_errors: false
  exclude_patterns: []

parse:
  myst_enable_extensions:
    - amsmath
    - dollarmath
    - colon_fence
    - deflist
    - substitution
    - html_image

bibtex_bibfiles:
  - book/references.bib

# No repository is named here: book/_ext/repo_links.py adds the repository
# button and the Binder/Colab launch buttons only when THZUUR_REPO_URL is set
# at build time (THZUUR_REPO_URL=https://github.com/OWNER/NAME jupyter-book build .).
repository:
  url: ""
  path_to_book: ""
  branch: main

launch_buttons:
  notebook_interface: jupyterlab

html:
  use_download_button: true
  use_repository_button: false
  use_issues_button: false

sphinx:
  extra_extensions:
    - sphinx_proof
    - sphinx_exercise
  local_extensions:
    dedupe_assets: book/_ext
    repo_links: book/_ext           # repository / launch buttons from THZUUR_REPO_URL
    notebook_downloads: book/_ext   # an .ipynb of each chapter in the download menu
    library_hash: book/_ext         # re-execute every chapter after a change to thzuur_lib
    prefetch_runs: book/_ext        # the results chapter's runs on the idle core, ahead of it
  config:
    hide_solutions: true  # student: no solutions
    # book/_ext/prefetch_runs.py: the page whose runs start early, and the pages
    # during which the background worker waits (they time a run or start processes)
    prefetch_runs_page: book/results
    prefetch_runs_alone: [book/algorithms, book/complexity, book/explore]
    nb_execution_raise_on_error: true
    nb_execution_show_tb: true
    bibtex_reference_style: author_year
    suppress_warnings: ["mystnb.unknown_mime_type"]
    # offline MathJax 3 (npm mathjax@3.2.2, see book/_static/mathjax/README.md)
    html_static_path: [book/_static]
    # the layout rules CSS can keep: display math and wide output tables scroll
    # inside the column, the explore chapter shows each figure once
    html_css_files: [layout.css]
    mathjax_path: mathjax/tex-chtml.js
    # offline widgets: RequireJS + @jupyter-widgets/html-manager from _static
    # (see book/_static/widgets/README.md) instead of myst-nb's CDN defaults
    nb_ipywidgets_js:
      widgets/require.js: {}
      widgets/widgets-config.js: {}
      widgets/embed-amd.js: {}
    mathjax3_config:
      tex:
        macros:
          q: "\\mathbf{q}"
          v: "\\mathbf{v}"
          R: "\\mathbb{R}"
          MSEE: "\\mathrm{MSEE}"
          SEE: "\\mathrm{SEE}"
          ASR: "\\mathrm{ASR}"
