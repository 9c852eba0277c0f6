"""Drop repeated <script>/<link> entries from each page.

With jupyter-book 1.0.4, Sphinx 7.4, sphinx-thebe 0.3.1 and
sphinx-togglebutton 0.4.5, the inline configuration scripts of thebe and
togglebutton are added twice to every page.  The second
``const THEBE_JS_URL = ...`` is a JavaScript error ("Identifier has already
been declared") in every browser.  This extension removes exact repeats
(same file, or same inline body, same attributes) at page-render time.  It runs first (priority 1) because
``html-page-context`` is emitted with ``emit_firstresult``: a later handler
that returns a template name stops the chain.
"""


def _key(asset):
    attrs = getattr(asset, "attributes", {}) or {}
    filename = getattr(asset, "filename", asset) or ""  # inline scripts: None or ""
    return (str(filename),
            tuple(sorted((k, str(v)) for k, v in attrs.items())))


def _dedupe(app, pagename, templatename, context, doctree):
    for name in ("script_files", "css_files"):
        assets = context.get(name)
        if not assets:
            continue
        seen, kept = set(), []
        for a in assets:
            k = _key(a)
            if k in seen:
                continue
            seen.add(k)
            kept.append(a)
        # in place: the list is the builder's own, to which later handlers
        # (sphinx.ext.mathjax among them) still add this page's scripts
        assets[:] = kept


def setup(app):
    app.connect("html-page-context", _dedupe, priority=1)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
