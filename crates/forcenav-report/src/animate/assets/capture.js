// forcenav-report animate_run: runs first; records script errors, unhandled rejections,
// failed resources and console.error/console.warn calls into <pre id="errors"> and counts
// them in <html data-errors>, for .ci/browser-test.sh.
(function () {
  "use strict";
  var list = [];
  function report(msg) {
    list.push(String(msg));
    document.documentElement.setAttribute("data-errors", String(list.length));
    var el = document.getElementById("errors");
    if (el) { el.textContent = list.join("\n"); el.hidden = false; }
  }
  window.addEventListener("error", function (e) {
    var t = e.target;
    if (t && t !== window && t.tagName) {
      report("failed to load <" + t.tagName.toLowerCase() + "> " + (t.src || t.href || ""));
    } else {
      report("error: " + (e.message || "unknown") + (e.filename ? " (" + e.filename + ":" + e.lineno + ")" : ""));
    }
  }, true);
  window.addEventListener("unhandledrejection", function (e) {
    var r = e.reason;
    report("unhandled rejection: " + (r && r.stack ? r.stack : r));
  });
  ["error", "warn"].forEach(function (k) {
    var orig = console[k];
    console[k] = function () {
      report("console." + k + ": " + Array.prototype.map.call(arguments, String).join(" "));
      return orig.apply(console, arguments);
    };
  });
})();
