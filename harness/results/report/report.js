// harness report: filters, keyboard, flip, swipe, onion skin, zoom, copy, plot links. No network.
// Every handler is delegated from the document, so a page of thousands of cards
// costs nothing to start.
"use strict";
(function () {
  const filters = document.getElementById("filters");
  const scene = document.getElementById("filter-scene");
  const text = document.getElementById("filter-text");
  const shown = document.getElementById("shown-count");
  let cards = null;
  let current = null;

  function allCards() {
    if (!cards) cards = Array.from(document.querySelectorAll(".card"));
    return cards;
  }

  function applyFilters() {
    const statuses = filters.querySelectorAll("input[name=status]");
    const wanted = new Set(Array.from(statuses).filter((b) => b.checked).map((b) => b.value));
    const needle = text.value.trim().toLowerCase();
    let count = 0;
    for (const card of allCards()) {
      const visible =
        (!scene.value || card.dataset.scene === scene.value) &&
        wanted.has(card.dataset.status) &&
        (!needle || card.dataset.name.toLowerCase().includes(needle));
      if (card.hidden === visible) card.hidden = !visible;
      if (visible) count += 1;
    }
    shown.textContent = count + " of " + allCards().length + " shown";
    // the closed list of passes says how many of its passes the filters leave
    const summary = document.querySelector("#passes summary");
    if (summary) {
      const total = Number(summary.dataset.total);
      const left = document.querySelectorAll("#passes .card:not([hidden])").length;
      summary.textContent =
        left === total ? total + " passed" : left + " of " + total + " passed match the filters";
    }
  }
  filters.addEventListener("input", applyFilters);
  filters.addEventListener("submit", (event) => event.preventDefault());

  function move(step) {
    const list = allCards().filter((c) => c.classList.contains("problem") && !c.hidden);
    if (!list.length) return;
    const at = list.indexOf(current);
    const next =
      list[at < 0 ? (step > 0 ? 0 : list.length - 1) : (at + step + list.length) % list.length];
    if (current) current.classList.remove("current");
    current = next;
    next.classList.add("current");
    next.focus({ preventScroll: true });
    next.scrollIntoView({ block: "start" });
    window.scrollBy(0, -document.querySelector("header.top").offsetHeight);
  }

  // Zoom. Every pane of a viewer shows the same window onto its image: the same zoom
  // and the same scroll. A viewer remembers its centre (data-cx, data-cy, in image
  // pixels), at first the largest cluster's middle: the slider zooms about it.
  function zoomOf(viewer) {
    return Number(viewer.querySelector(".zoom").value);
  }

  function setZoom(viewer, zoom) {
    const value = Math.max(1, Math.min(16, Math.round(zoom)));
    viewer.style.setProperty("--zoom", String(value));
    viewer.querySelector(".zoom").value = String(value);
    viewer.querySelector(".zoom-value").textContent = value + "×";
    return value;
  }

  // Scroll every pane so that image pixel (x, y) is at (px, py) of the pane, or its middle.
  function place(viewer, x, y, px, py) {
    const zoom = zoomOf(viewer);
    viewer.dataset.free = "";
    for (const pane of viewer.querySelectorAll(".scroll")) {
      pane.scrollLeft = x * zoom - (px === undefined ? pane.clientWidth / 2 : px);
      pane.scrollTop = y * zoom - (py === undefined ? pane.clientHeight / 2 : py);
    }
  }

  function centre(viewer, x, y) {
    viewer.dataset.cx = String(x);
    viewer.dataset.cy = String(y);
    place(viewer, x, y);
  }

  // Zoom about the viewer's centre, or, given a pane and a pointer, about the pixel under it.
  function zoomTo(viewer, zoom, pane, clientX, clientY) {
    if (!pane) {
      setZoom(viewer, zoom);
      place(viewer, Number(viewer.dataset.cx), Number(viewer.dataset.cy));
      return;
    }
    const rect = pane.getBoundingClientRect();
    const px = clientX - rect.left - pane.clientLeft;
    const py = clientY - rect.top - pane.clientTop;
    const before = zoomOf(viewer);
    const x = (pane.scrollLeft + px) / before;
    const y = (pane.scrollTop + py) / before;
    const after = setZoom(viewer, zoom);
    place(viewer, x, y, px, py);
    viewer.dataset.cx = String(x + (pane.clientWidth / 2 - px) / after);
    viewer.dataset.cy = String(y + (pane.clientHeight / 2 - py) / after);
  }

  // Centre every pane on (x, y), zoomed in, if need be, until `side` pixels fill a pane.
  function focusOn(viewer, x, y, side) {
    const pane = viewer.querySelector(".scroll");
    const wanted = Math.floor(Math.min(pane.clientWidth, pane.clientHeight) / Math.max(side, 1));
    if (wanted > zoomOf(viewer)) setZoom(viewer, wanted);
    centre(viewer, x, y);
  }

  let pointer = null; // where the pointer last was: + and - zoom about it over a pane
  document.addEventListener("pointermove", (event) => {
    pointer = { x: event.clientX, y: event.clientY };
  });

  function paneUnderPointer() {
    if (!pointer) return null;
    const under = document.elementFromPoint(pointer.x, pointer.y);
    return under ? under.closest(".viewer .scroll") : null;
  }

  function zoomByKey(factor) {
    const pane = paneUnderPointer();
    if (pane) {
      const viewer = pane.closest(".viewer");
      zoomTo(viewer, zoomOf(viewer) * factor, pane, pointer.x, pointer.y);
      return true;
    }
    const viewer = current ? current.querySelector(".viewer") : null;
    if (!viewer) return false;
    zoomTo(viewer, zoomOf(viewer) * factor, null);
    return true;
  }

  document.addEventListener(
    "wheel",
    (event) => {
      const pane = event.target instanceof Element ? event.target.closest(".viewer .scroll") : null;
      if (!pane) return;
      const viewer = pane.closest(".viewer");
      if (!(event.ctrlKey || event.metaKey)) {
        viewer.dataset.free = "1"; // the user scrolls: the centre follows
        return;
      }
      event.preventDefault();
      if (!event.deltaY) return;
      zoomTo(viewer, zoomOf(viewer) * (event.deltaY < 0 ? 2 : 0.5), pane, event.clientX, event.clientY);
    },
    { passive: false }
  );

  document.addEventListener("pointerdown", (event) => {
    const pane = event.target instanceof Element ? event.target.closest(".viewer .scroll") : null;
    if (pane) pane.closest(".viewer").dataset.free = "1"; // a scrollbar dragged
  });

  document.addEventListener("click", (event) => {
    if (!(event.target instanceof Element)) return;
    const box = event.target.closest(".viewer rect.box");
    if (box) {
      const [x, y, w, h] = ["x", "y", "width", "height"].map((a) => Number(box.getAttribute(a)));
      focusOn(box.closest(".viewer"), x + w / 2, y + h / 2, 1.5 * Math.max(w, h, 16));
      return;
    }
    const crop = event.target.closest(".viewer .crop");
    if (crop) {
      const rect = crop.getBoundingClientRect();
      const scale = Number(crop.dataset.scale);
      const x = Number(crop.dataset.left) + (event.clientX - rect.left - crop.clientLeft) / scale;
      const y = Number(crop.dataset.top) + (event.clientY - rect.top - crop.clientTop) / scale;
      focusOn(crop.closest(".viewer"), x, y, 24);
    }
  });

  // Panes that open smaller than their image open on the largest cluster.
  for (const viewer of document.querySelectorAll(".viewer")) {
    const d = viewer.dataset;
    const zoom = Number(d.fit);
    if (Number(d.w) * zoom > 320 || Number(d.h) * zoom > 320) {
      place(viewer, Number(d.cx), Number(d.cy));
    }
  }

  document.addEventListener("keydown", (event) => {
    const tag = event.target.tagName;
    if (tag === "INPUT" || tag === "SELECT" || tag === "TEXTAREA") return;
    if (event.ctrlKey || event.metaKey || event.altKey) return;
    if (event.key === "j" || event.key === "ArrowDown") move(1);
    else if (event.key === "k" || event.key === "ArrowUp") move(-1);
    else if (event.key === "f" && current) {
      const flip = current.querySelector(".flip");
      if (flip) flip.classList.toggle("flipped");
    } else if (event.key === "+" || event.key === "=") {
      if (!zoomByKey(2)) return;
    } else if (event.key === "-") {
      if (!zoomByKey(0.5)) return;
    } else return;
    event.preventDefault();
  });

  document.addEventListener("input", (event) => {
    const control = event.target;
    const viewer = control.closest(".viewer");
    if (!viewer) return;
    if (control.classList.contains("zoom")) zoomTo(viewer, Number(control.value), null);
    else if (control.classList.contains("swipe-slider")) {
      control.closest(".swipe").style.setProperty("--swipe", control.value + "%");
    } else if (control.classList.contains("onion-slider")) {
      control.closest(".onion").style.setProperty("--onion", String(control.value / 100));
    }
  });

  document.addEventListener("change", (event) => {
    const control = event.target;
    if (control.classList.contains("show-boxes")) {
      control.closest(".viewer").classList.toggle("no-boxes", !control.checked);
    }
  });

  let syncing = false;
  document.addEventListener(
    "scroll",
    (event) => {
      const pane = event.target;
      if (syncing || !(pane instanceof Element) || !pane.classList.contains("scroll")) return;
      const viewer = pane.closest(".viewer");
      syncing = true;
      for (const other of viewer.querySelectorAll(".scroll")) {
        if (other !== pane) {
          other.scrollLeft = pane.scrollLeft;
          other.scrollTop = pane.scrollTop;
        }
      }
      syncing = false;
      if (viewer.dataset.free) {
        const zoom = zoomOf(viewer);
        viewer.dataset.cx = String((pane.scrollLeft + pane.clientWidth / 2) / zoom);
        viewer.dataset.cy = String((pane.scrollTop + pane.clientHeight / 2) / zoom);
      }
    },
    true
  );

  function copyText(value) {
    if (navigator.clipboard && window.isSecureContext) {
      return navigator.clipboard.writeText(value);
    }
    const area = document.createElement("textarea");
    area.value = value;
    document.body.appendChild(area);
    area.select();
    const done = document.execCommand("copy");
    area.remove();
    return done ? Promise.resolve() : Promise.reject(new Error("copy refused"));
  }

  // A link to a card (a plot's point, a pose's other frame) shows it, filters or not:
  // a pass sits in the closed list of passes, which opens.
  document.addEventListener("click", (event) => {
    const link = event.target.closest('a[href^="#r-"]');
    if (!link) return;
    const card = document.getElementById(decodeURIComponent(link.getAttribute("href").slice(1)));
    if (!card) return;
    event.preventDefault();
    const list = card.closest("details");
    if (list) list.open = true;
    card.hidden = false;
    if (current) current.classList.remove("current");
    current = card;
    card.classList.add("current");
    history.pushState(null, "", "#" + card.id);
    card.scrollIntoView({ block: "start" });
    window.scrollBy(0, -document.querySelector("header.top").offsetHeight);
  });

  document.addEventListener("click", (event) => {
    const button = event.target.closest("button.copy");
    if (!button) return;
    copyText(button.dataset.copy).then(
      () => { button.textContent = "copied"; },
      () => { button.textContent = "copy failed: select the command"; }
    );
  });
})();
