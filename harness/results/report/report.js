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

  function setZoom(viewer, zoom) {
    const value = Math.max(1, Math.min(16, Math.round(zoom)));
    viewer.style.setProperty("--zoom", String(value));
    viewer.querySelector(".zoom").value = String(value);
    viewer.querySelector(".zoom-value").textContent = value + "×";
  }

  document.addEventListener("keydown", (event) => {
    const tag = event.target.tagName;
    if (tag === "INPUT" || tag === "SELECT" || tag === "TEXTAREA") return;
    if (event.ctrlKey || event.metaKey || event.altKey) return;
    const viewer = current ? current.querySelector(".viewer") : null;
    if (event.key === "j" || event.key === "ArrowDown") move(1);
    else if (event.key === "k" || event.key === "ArrowUp") move(-1);
    else if (event.key === "f" && current) {
      const flip = current.querySelector(".flip");
      if (flip) flip.classList.toggle("flipped");
    } else if ((event.key === "+" || event.key === "=") && viewer) {
      setZoom(viewer, Number(viewer.querySelector(".zoom").value) * 2);
    } else if (event.key === "-" && viewer) {
      setZoom(viewer, Number(viewer.querySelector(".zoom").value) / 2);
    } else return;
    event.preventDefault();
  });

  document.addEventListener("input", (event) => {
    const control = event.target;
    const viewer = control.closest(".viewer");
    if (!viewer) return;
    if (control.classList.contains("zoom")) setZoom(viewer, Number(control.value));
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
      syncing = true;
      for (const other of pane.closest(".viewer").querySelectorAll(".scroll")) {
        if (other !== pane) {
          other.scrollLeft = pane.scrollLeft;
          other.scrollTop = pane.scrollTop;
        }
      }
      syncing = false;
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
