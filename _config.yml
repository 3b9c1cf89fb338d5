# Jupyter Book 1 configuration of the runimpact book.
# Build with scripts/build-book (installs the offline JavaScript assets first),
# or by hand: jupyter-book build . -W -n --keep-going
title: "Running impact: computer models"
author: The runimpact developers
copyright: "2025"
logo: ""
only_build_toc_files: true
exclude_patterns:
  - ".*"
  - "**/.*"
  - _build
  - .venv
  - node_modules
  - src
  - tests
  - scripts
  - benchmarks
  - "**.ipynb_checkpoints"
  - "**README.md"
  - "book/_ext"

execute:
  execute_notebooks: cache
  cache: _build/.jupyter_cache
  timeout: 600
  allow_errors: false
  show_tb: true
  run_in_temp: false
  stderr_output: show

parse:
  myst_enable_extensions:
    - amsmath
    - colon_fence
    - deflist
    - dollarmath
    - substitution
    - tasklist

bibtex_bibfiles:
  - book/references.bib
bibtex_reference_style: author_year

html:
  use_edit_page_button: false
  use_repository_button: false
  use_issues_button: false
  use_multitoc_numbering: true
  home_page_in_navbar: true
  baseurl: ""
  favicon: ""
  analytics:
    google_analytics_id: ""
    plausible_analytics_domain: ""
  comments:
    hypothesis: false
    utterances: false

launch_buttons:
  notebook_interface: classic
  binderhub_url: ""
  jupyterhub_url: ""
  thebe: false
  colab_url: ""
  deepnote_url: ""

repository:
  url: ""
  path_to_book: ""
  branch: main

latex:
  latex_engine: xelatex

sphinx:
  recursive_update: true
  local_extensions:
    runimpact_book: book/_ext
  config:
    # Jupyter Book's default list without sphinx_thebe: its inline config
    # script is added twice per page (a JavaScript error) and names a CDN;
    # launch buttons are off anyway.  Jupyter Book appends the LaTeX and
    # multitoc extensions itself.
    extensions:
      - sphinx_togglebutton
      - sphinx_copybutton
      - myst_nb
      - jupyter_book
      - sphinx_external_toc
      - sphinx.ext.intersphinx
      - sphinx_design
      - sphinx_book_theme
      # Exercises and solutions (the chapters' {exercise}, {solution-start}
      # and {solution-end}); the teacher's build drops the solutions in
      # runimpact_book (hide_solutions would leave a gated solution's cells).
      - sphinx_exercise
      - runimpact_book
      - sphinx_comments
      - sphinxcontrib.bibtex
    # Everything the pages load comes from _static (book/_static/vendor/ is
    # filled from node_modules by scripts/build-book); nothing from a CDN.
    html_static_path: [book/_static, src/runimpact/book/_static]
    html_js_files:
      - runimpact-explorer.js
    mathjax_path: vendor/mathjax/tex-chtml.js
    nb_ipywidgets_js:
      vendor/require.js: {}
      vendor/html-manager/embed-amd.js:
        data-jupyter-widgets-cdn: "_static/vendor/html-manager/missing/"
        data-jupyter-widgets-cdn-only: "true"
    # Static HTML has no kernel: prefer the explorer's text/html (sliders
    # drawn by runimpact-explorer.js) over the ipywidgets view.  Outputs
    # that only have a widget view still use it.
    nb_mime_priority_overrides:
      - ["*", "application/vnd.jupyter.widget-view+json", 95]
    nb_merge_streams: true
    # text/markdown outputs (tables built by the chapters) are parsed as MyST,
    # which has tables; the default, CommonMark, has none.
    nb_render_markdown_format: myst
    html_theme_options:
      search_bar_text: "Search this book..."
      use_download_button: true
      use_fullscreen_button: true
      show_navbar_depth: 1
      analytics: {}
    html_show_sourcelink: false
    html_context:
      default_mode: auto
    suppress_warnings: ["myst.domains"]
    nitpick_ignore: []
