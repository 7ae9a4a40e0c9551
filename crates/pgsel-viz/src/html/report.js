// pgsel report: builds the ranking table from the JSON in #pgsel-data and sorts it.
// No libraries. Every user string goes in with textContent, never as markup.
(function () {
  "use strict";
  var data = JSON.parse(document.getElementById("pgsel-data").textContent);
  var table = document.getElementById("pgsel-table");
  var tbody = document.getElementById("pgsel-rows");
  var grasps = data.grasps || [];
  var ranked = table.getAttribute("data-order").split(" ").filter(function (x) {
    return x !== "";
  }).map(Number);
  var OBJ = ["collision", "torque", "safety", "manipulability"];
  var SYM = { collision: "C", torque: "T", safety: "S", manipulability: "M" };
  var UNIT = { collision: "1/m", torque: "(N·m·s)²", safety: "kg", manipulability: "s/m²" };
  if ((data.settings || {}).manipulability_jacobian === "full") { UNIT.manipulability = ""; }

  function fin(x) { return typeof x === "number" && isFinite(x); }
  function exp4(x) { return x.toExponential(4).replace("e+", "e"); }
  function signed3(x) {
    var s = x.toFixed(3);
    return s.charAt(0) === "-" ? s : "+" + s;
  }
  function el(tag, cls, text) {
    var e = document.createElement(tag);
    if (cls) { e.className = cls; }
    if (text !== undefined && text !== null) { e.textContent = text; }
    return e;
  }
  function numCell(td, x, fmt) {
    if (fin(x)) {
      td.textContent = fmt(x);
      td.title = String(x);
    } else {
      td.textContent = "–";
      td.classList.add("null");
    }
  }
  function zTint(td, z) {
    if (!fin(z)) { return; }
    var a = Math.min(Math.abs(z), 2.5) / 2.5 * 0.45;
    td.style.backgroundColor = z < 0 ? "rgba(33,113,181," + a.toFixed(3) + ")"
      : "rgba(203,24,29," + a.toFixed(3) + ")";
  }
  function pad(n) { var s = String(n); while (s.length < 9) { s = "0" + s; } return s; }

  var anySource = grasps.some(function (g) { return !!g.source; });
  var anyScore = grasps.some(function (g) { return g.source && fin(g.source.score); });
  var anyWidth = grasps.some(function (g) { return g.source && fin(g.source.width); });

  // Columns: key (as in #sort=KEY), header, sort value (null sorts last), cell.
  var cols = [];
  cols.push({ key: "rank", label: "rank", num: true,
    value: function (g) { return g.rank; },
    cell: function (td, g) {
      td.textContent = g.rank === null ? "–" : String(g.rank);
      if (g.index === data.best) { td.appendChild(el("span", "star", " ★")); }
    } });
  cols.push({ key: "id", label: "id", num: false, cls: "id",
    value: function (g) { return g.id; },
    cell: function (td, g) { td.textContent = g.id; td.title = "index " + g.index; } });
  // Columns with span: true are one cell holding the reason's message in the rows of
  // infeasible grasps (they have no score, costs or z-scores).
  cols.push({ key: "score", label: "score S", num: true, span: true, title: "Σ w_i z_i, lower is better",
    value: function (g) { return fin(g.score) ? g.score : null; },
    cell: function (td, g) { numCell(td, g.score, signed3); td.classList.add("score"); } });
  OBJ.forEach(function (o) {
    cols.push({ key: o, label: "J_" + SYM[o], group: "raw costs", num: true, span: true, unit: UNIT[o],
      title: o + " cost" + (UNIT[o] ? " (" + UNIT[o] + ")" : ""),
      value: function (g) { return g.costs && fin(g.costs[o]) ? g.costs[o] : null; },
      cell: function (td, g) {
        numCell(td, g.costs ? g.costs[o] : null, exp4);
        if (data.winners && data.winners[o] === g.index) {
          td.classList.add("win");
          td.title += " (smallest " + o + " cost)";
        }
      } });
  });
  OBJ.forEach(function (o) {
    cols.push({ key: "z_" + o, label: "z_" + SYM[o], group: "z-scores", num: true, span: true,
      title: "z-score of the " + o + " cost over the feasible grasps",
      value: function (g) { return g.zscores && fin(g.zscores[o]) ? g.zscores[o] : null; },
      cell: function (td, g) {
        var z = g.zscores ? g.zscores[o] : null;
        numCell(td, z, signed3);
        zTint(td, z);
      } });
  });
  cols.push({ key: "min_clearance", label: "min clearance", unit: "mm", num: true,
    title: "smallest arm–obstacle distance over the trajectory",
    value: function (g) { return fin(g.min_clearance) ? g.min_clearance : null; },
    cell: function (td, g) {
      numCell(td, g.min_clearance, function (x) { return (x * 1000).toFixed(2); });
      if (fin(g.min_clearance)) { td.title = g.min_clearance + " m"; }
    } });
  cols.push({ key: "closest", label: "closest link ↔ obstacle", num: false, cls: "text",
    value: function (g) { return g.closest ? g.closest.link + "\u0000" + g.closest.obstacle : null; },
    cell: function (td, g) {
      if (!g.closest) { td.textContent = "–"; td.classList.add("null"); return; }
      td.textContent = g.closest.link + " ↔ " + g.closest.obstacle;
      td.appendChild(el("span", "at", " @" + g.closest.sample));
    } });
  cols.push({ key: "pareto", label: "Pareto", num: true, desc: true,
    title: "on the Pareto front of the raw costs",
    value: function (g) { return g.pareto ? 1 : 0; },
    cell: function (td, g) { td.textContent = g.pareto ? "P" : ""; td.classList.add("mark"); } });
  if (anySource) {
    cols.push({ key: "source_file", label: "source", num: false, cls: "text",
      value: function (g) { return g.source ? g.source.file + "\u0000" + pad(g.source.row) : null; },
      cell: function (td, g) {
        if (!g.source) { td.textContent = "–"; td.classList.add("null"); return; }
        td.textContent = g.source.file;
        td.appendChild(el("span", "at", " row " + g.source.row));
        td.title = g.source.format + " file, 0-based row";
      } });
  }
  if (anyScore) {
    cols.push({ key: "source_score", label: "detector score", num: true, desc: true,
      value: function (g) { return g.source && fin(g.source.score) ? g.source.score : null; },
      cell: function (td, g) {
        numCell(td, g.source ? g.source.score : null, function (x) { return x.toFixed(4); });
      } });
  }
  if (anyWidth) {
    cols.push({ key: "source_width", label: "width", unit: "mm", num: true,
      value: function (g) { return g.source && fin(g.source.width) ? g.source.width : null; },
      cell: function (td, g) {
        numCell(td, g.source ? g.source.width : null, function (x) { return (x * 1000).toFixed(1); });
      } });
  }
  cols.push({ key: "reason", label: "status", num: false, cls: "status",
    title: "ok, or the first failed check: code, sample and message",
    value: function (g) { return g.reason ? g.reason.code : null; },
    cell: function (td, g) {
      if (!g.reason) { td.appendChild(el("span", "ok", "ok")); return; }
      td.appendChild(el("span", "code", g.reason.code));
      if (g.reason.sample !== null && g.reason.sample !== undefined) {
        td.appendChild(el("span", "at", " @" + g.reason.sample));
      }
      td.title = g.reason.message;
    } });
  var spanCount = cols.filter(function (c) { return c.span; }).length;
  var byKey = {};
  cols.forEach(function (c) { byKey[c.key] = c; });

  // Header: grouped columns (raw costs, z-scores) get a spanning cell above them.
  var thead = table.tHead;
  var top = document.createElement("tr");
  var sub = document.createElement("tr");
  var buttons = {};
  function sortButton(c) {
    var b = el("button", "sort");
    b.type = "button";
    b.appendChild(document.createTextNode(c.label.replace(/_(\w)$/, "")));
    var m = /_(\w)$/.exec(c.label);
    if (m) { b.appendChild(el("sub", null, m[1])); }
    if (c.unit) { b.appendChild(el("span", "unit", c.unit)); }
    b.appendChild(el("span", "arrow", ""));
    if (c.title) { b.title = c.title; }
    b.addEventListener("click", function () { clickSort(c.key); });
    buttons[c.key] = b;
    return b;
  }
  cols.forEach(function (c, i) {
    var th = el("th", c.num ? "num" : "text");
    th.setAttribute("data-key", c.key);
    th.appendChild(sortButton(c));
    if (c.group) {
      if (i === 0 || cols[i - 1].group !== c.group) {
        var n = cols.filter(function (d) { return d.group === c.group; }).length;
        var g = el("th", "group", c.group);
        g.colSpan = n;
        top.appendChild(g);
      }
      sub.appendChild(th);
    } else {
      th.rowSpan = 2;
      top.appendChild(th);
    }
  });
  thead.appendChild(top);
  thead.appendChild(sub);

  function render(order) {
    var frag = document.createDocumentFragment();
    order.forEach(function (i) {
      var g = grasps[i];
      var tr = document.createElement("tr");
      tr.setAttribute("data-index", String(g.index));
      tr.setAttribute("data-rank", g.rank === null ? "" : String(g.rank));
      tr.setAttribute("data-reason", g.reason ? g.reason.code : "");
      if (!g.feasible) { tr.className = "infeasible"; }
      if (g.index === data.best) { tr.className = "best"; }
      var spanned = false;
      cols.forEach(function (c) {
        if (c.span && !g.costs && g.reason) {
          if (!spanned) {
            var m = el("td", "reason-msg", g.reason.message);
            m.colSpan = spanCount;
            tr.appendChild(m);
            spanned = true;
          }
          return;
        }
        var td = el("td", c.num ? "num" : (c.cls || ""));
        c.cell(td, g);
        tr.appendChild(td);
      });
      frag.appendChild(tr);
    });
    while (tbody.firstChild) { tbody.removeChild(tbody.firstChild); }
    tbody.appendChild(frag);
  }

  var current = null; // {key, desc}
  function sortBy(key, desc) {
    var c = byKey[key];
    if (!c) { current = null; render(ranked); mark(); return; }
    var rows = ranked.map(function (i, pos) { return { i: i, pos: pos, v: c.value(grasps[i]) }; });
    rows.sort(function (a, b) {
      var an = a.v === null || a.v === undefined;
      var bn = b.v === null || b.v === undefined;
      if (an || bn) { return an === bn ? a.pos - b.pos : (an ? 1 : -1); }
      var d = c.num ? a.v - b.v : (a.v < b.v ? -1 : (a.v > b.v ? 1 : 0));
      if (desc) { d = -d; }
      return d || a.pos - b.pos;
    });
    current = { key: key, desc: desc };
    render(rows.map(function (r) { return r.i; }));
    mark();
  }
  function mark() {
    cols.forEach(function (c) {
      var th = buttons[c.key].parentNode;
      var on = current && current.key === c.key;
      th.setAttribute("aria-sort", on ? (current.desc ? "descending" : "ascending") : "none");
      buttons[c.key].lastChild.textContent = on ? (current.desc ? " ▼" : " ▲") : "";
    });
  }
  function clickSort(key) {
    var desc = current && current.key === key ? !current.desc : !!byKey[key].desc;
    sortBy(key, desc);
    try {
      history.replaceState(null, "", "#sort=" + (desc ? "-" : "") + key);
    } catch (e) { /* some browsers refuse for file: URLs; the sort still applies */ }
  }
  function fromHash() {
    var h = (location.hash || "").replace(/^#/, "");
    var want = null;
    h.split("&").forEach(function (p) {
      if (p.indexOf("sort=") === 0) { want = decodeURIComponent(p.slice(5)); }
    });
    if (want === null || want === "") { current = null; render(ranked); mark(); return; }
    var desc = want.charAt(0) === "-";
    sortBy(desc ? want.slice(1) : want, desc);
  }
  window.addEventListener("hashchange", fromHash);
  fromHash();

  // The embedded JSON as a file.
  var dl = document.getElementById("pgsel-download");
  if (dl) {
    dl.addEventListener("click", function (ev) {
      ev.preventDefault();
      var blob = new Blob([JSON.stringify(data, null, 2) + "\n"], { type: "application/json" });
      var a = document.createElement("a");
      a.href = URL.createObjectURL(blob);
      a.download = "pgsel-ranking.json";
      document.body.appendChild(a);
      a.click();
      setTimeout(function () { URL.revokeObjectURL(a.href); a.remove(); }, 0);
    });
  }
})();
