// Loaded between require.js and embed-amd.js (nb_ipywidgets_js in _config.yml).
// Written for this book (not part of any npm package).
(function () {
  "use strict";
  // 1. The widget manager's modules are defined inside embed-amd.js; webpack
  //    loads their fonts next to each module's RequireJS URL.  Map those URLs
  //    to this folder, where the fonts are, instead of the page's folder.
  var here = new URL(".", document.currentScript.src).href.replace(/\/$/, "");
  window.require.config({
    paths: {"@jupyter-widgets/html-manager/dist": here, "@jupyter-widgets": here}
  });
  // 2. @jupyter-widgets/base typesets widget labels with the MathJax 2 API
  //    (MathJax.Hub.Queue); the book loads MathJax 3.  Give MathJax 3 that
  //    entry point before the widgets render (on the window's load event).
  window.addEventListener("load", function () {
    var mj = window.MathJax;
    if (!mj || mj.Hub) { return; }
    mj.Hub = {
      Queue: function () {
        Array.prototype.forEach.call(arguments, function (cmd) {
          if (Array.isArray(cmd) && cmd[0] === "Typeset" && cmd[2] && mj.typesetPromise) {
            var ready = mj.startup && mj.startup.promise ? mj.startup.promise : Promise.resolve();
            ready.then(function () { return mj.typesetPromise([cmd[2]]); })
                 .catch(function (err) { console.warn("MathJax could not typeset a widget label", err); });
          }
        });
      }
    };
  });
})();
