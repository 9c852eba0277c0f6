# Student edition: _config.yml without the exercises' solutions.  GENERATED from
# _config.yml by `python -m thzuur_lib.exercises --student-config`; do not edit.
# Build:  jupyter-book build . --config _config_student.yml --path-output _build_student
title: "THz meets untrusted UAV relaying: a teaching book (student edition)"  # student
author: The thzuur_lib developers
copyright: "2026"
logo: ""
only_build_toc_files: true
exclude_patterns: [_build, _build_student, "**.ipynb_checkpoints", "**/README.md", README.md, .github, .pytest_cache, .hypothesis, .cache, benchmarks, tests, "*.egg-info", venv, .venv]

execute:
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

repository:
  url: https://github.com/thzuur/thzuur-book
  path_to_book: ""
  branch: main

launch_buttons:
  notebook_interface: jupyterlab
  binderhub_url: https://mybinder.org
  colab_url: https://colab.research.google.com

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
  config:
    hide_solutions: true  # student: no solutions
    nb_execution_raise_on_error: true
    nb_execution_show_tb: true
    bibtex_reference_style: author_year
    suppress_warnings: ["mystnb.unknown_mime_type"]
    # offline MathJax 3 (npm mathjax@3.2.2, see book/_static/mathjax/README.md)
    html_static_path: [book/_static]
    mathjax_path: mathjax/tex-chtml.js
    mathjax3_config:
      tex:
        macros:
          q: "\\mathbf{q}"
          v: "\\mathbf{v}"
          R: "\\mathbb{R}"
          MSEE: "\\mathrm{MSEE}"
          SEE: "\\mathrm{SEE}"
          ASR: "\\mathrm{ASR}"
