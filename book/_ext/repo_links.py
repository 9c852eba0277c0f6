"""Repository button and launch buttons only when a repository URL is given.

jupyter-book 1.x reads ``_config.yml`` as static YAML, so a URL typed there
is shown whether or not the repository exists.  ``_config.yml`` therefore
names no repository; this extension reads the environment at build time:

``THZUUR_REPO_URL``
    e.g. ``https://github.com/OWNER/NAME``.  When set: the repository button,
    and the Binder and (for GitHub) Colab launch buttons on every notebook
    page.  When unset or empty: none of them, and no link to any repository.
``THZUUR_REPO_BRANCH``
    The branch the launch buttons open (default ``main``).

Example::

    THZUUR_REPO_URL=https://github.com/OWNER/NAME jupyter-book build .
"""
from __future__ import annotations

import os

BINDER_URL = "https://mybinder.org"
COLAB_URL = "https://colab.research.google.com"


def theme_options_for(url: str, branch: str = "main", base: dict | None = None) -> dict:
    """``html_theme_options`` with the repository parts set from ``url`` ('' for none)."""
    opts = dict(base or {})
    launch = dict(opts.get("launch_buttons") or {})
    url = (url or "").strip().rstrip("/")
    if url.endswith(".git"):
        url = url[:-4]
    for key in ("binderhub_url", "colab_url", "jupyterhub_url", "deepnote_url", "jupyterlite_url"):
        launch[key] = ""
    launch["thebe"] = False
    if url:
        launch["binderhub_url"] = BINDER_URL
        if url.startswith("https://github.com/"):
            launch["colab_url"] = COLAB_URL
    opts.update(repository_url=url, repository_branch=branch or "main",
                use_repository_button=bool(url), use_issues_button=False,
                use_edit_page_button=False, use_source_button=False,
                launch_buttons=launch)
    return opts


def _config_inited(app, config):
    url = os.environ.get("THZUUR_REPO_URL", "")
    branch = os.environ.get("THZUUR_REPO_BRANCH", "") or "main"
    config.html_theme_options = theme_options_for(url, branch, config.html_theme_options)


def setup(app):
    app.connect("config-inited", _config_inited)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
