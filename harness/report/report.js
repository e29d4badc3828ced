// harness report: filters, keyboard, flip, swipe, onion skin, zoom, copy. No network.
"use strict";
(function () {
  const cards = Array.from(document.querySelectorAll(".card"));
  const scene = document.getElementById("filter-scene");
  const text = document.getElementById("filter-text");
  const statuses = Array.from(document.querySelectorAll("#filters input[name=status]"));
  const shown = document.getElementById("shown-count");
  let current = -1;

  function applyFilters() {
    const wanted = new Set(statuses.filter((box) => box.checked).map((box) => box.value));
    const needle = text.value.trim().toLowerCase();
    let count = 0;
    for (const card of cards) {
      const visible =
        (!scene.value || card.dataset.scene === scene.value) &&
        wanted.has(card.dataset.status) &&
        (!needle || card.dataset.name.toLowerCase().includes(needle));
      card.hidden = !visible;
      if (visible) count += 1;
    }
    shown.textContent = count + " of " + cards.length + " shown";
  }
  document.getElementById("filters").addEventListener("input", applyFilters);
  document.getElementById("filters").addEventListener("submit", (event) => event.preventDefault());
  applyFilters();

  function problems() {
    return cards.filter((card) => card.classList.contains("problem") && !card.hidden);
  }

  function move(step) {
    const list = problems();
    if (!list.length) return;
    const at = list.indexOf(cards[current]);
    const next = list[at < 0 ? (step > 0 ? 0 : list.length - 1) : (at + step + list.length) % list.length];
    if (current >= 0) cards[current].classList.remove("current");
    current = cards.indexOf(next);
    next.classList.add("current");
    next.focus({ preventScroll: true });
    next.scrollIntoView({ block: "start" });
    window.scrollBy(0, -document.querySelector("header.top").offsetHeight);
  }

  function setZoom(viewer, zoom) {
    const value = Math.max(1, Math.min(16, Math.round(zoom)));
    viewer.style.setProperty("--zoom", String(value));
    const slider = viewer.querySelector(".zoom");
    slider.value = String(value);
    viewer.querySelector(".zoom-value").textContent = value + "×";
  }

  document.addEventListener("keydown", (event) => {
    const tag = event.target.tagName;
    if (tag === "INPUT" || tag === "SELECT" || tag === "TEXTAREA") return;
    if (event.ctrlKey || event.metaKey || event.altKey) return;
    const card = current >= 0 ? cards[current] : null;
    const viewer = card ? card.querySelector(".viewer") : null;
    if (event.key === "j" || event.key === "ArrowDown") move(1);
    else if (event.key === "k" || event.key === "ArrowUp") move(-1);
    else if (event.key === "f" && card) {
      const flip = card.querySelector(".flip");
      if (flip) flip.classList.toggle("flipped");
    } else if ((event.key === "+" || event.key === "=") && viewer) {
      setZoom(viewer, Number(viewer.querySelector(".zoom").value) * 2);
    } else if (event.key === "-" && viewer) {
      setZoom(viewer, Number(viewer.querySelector(".zoom").value) / 2);
    } else return;
    event.preventDefault();
  });

  for (const viewer of document.querySelectorAll(".viewer")) {
    const scrolls = Array.from(viewer.querySelectorAll(".scroll"));
    let syncing = false;
    for (const scroll of scrolls) {
      scroll.addEventListener("scroll", () => {
        if (syncing) return;
        syncing = true;
        for (const other of scrolls) {
          if (other !== scroll) {
            other.scrollLeft = scroll.scrollLeft;
            other.scrollTop = scroll.scrollTop;
          }
        }
        syncing = false;
      });
    }
    viewer.querySelector(".zoom").addEventListener("input", (event) => {
      setZoom(viewer, Number(event.target.value));
    });
    const boxes = viewer.querySelector(".show-boxes");
    if (boxes) {
      boxes.addEventListener("change", () => viewer.classList.toggle("no-boxes", !boxes.checked));
    }
    const swipe = viewer.querySelector(".swipe-slider");
    if (swipe) {
      swipe.addEventListener("input", () => {
        swipe.closest(".swipe").style.setProperty("--swipe", swipe.value + "%");
      });
    }
    const onion = viewer.querySelector(".onion-slider");
    if (onion) {
      onion.addEventListener("input", () => {
        onion.closest(".onion").style.setProperty("--onion", String(onion.value / 100));
      });
    }
  }

  function copyText(value) {
    if (navigator.clipboard && window.isSecureContext) {
      return navigator.clipboard.writeText(value);
    }
    const area = document.createElement("textarea");
    area.value = value;
    document.body.appendChild(area);
    area.select();
    document.execCommand("copy");
    area.remove();
    return Promise.resolve();
  }

  for (const button of document.querySelectorAll("button.copy")) {
    button.addEventListener("click", () => {
      copyText(button.dataset.copy).then(
        () => { button.textContent = "copied"; },
        () => { button.textContent = "copy failed: select the command"; }
      );
    });
  }
})();
