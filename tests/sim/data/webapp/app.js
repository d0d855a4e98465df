// Web Notes: a hash-routed multi-screen app used by robotest's web device tests.
"use strict";

const screens = ["home", "form", "saved", "about"];
let taps = 0;

function show(name) {
  for (const id of screens) {
    document.getElementById(id).hidden = id !== name;
  }
}

function route() {
  const name = location.hash.slice(1);
  show(screens.includes(name) ? name : "home");
}

function go(name) {
  location.hash = name;
}

function count() {
  taps += 1;
  document.getElementById("counter").textContent = "Taps: " + taps;
}

function save() {
  const text = document.getElementById("note").value.trim();
  const urgent = document.getElementById("urgent").checked;
  if (text.length === 0 && !urgent) {
    document.getElementById("form-error").textContent = "Write a note or mark it urgent";
    return;
  }
  document.getElementById("form-error").textContent = "";
  document.getElementById("saved-text").textContent = urgent ? "Urgent: " + (text || "(empty)") : text;
  go("saved");
}

function exportNotes() {
  // An injected bug: the export list was never created.
  const list = null;
  return list.join(",");
}

function sync() {
  document.getElementById("sync-state").textContent = "Synced";
}

document.getElementById("count").addEventListener("click", count);
document.getElementById("to-form").addEventListener("click", () => go("form"));
document.getElementById("to-about").addEventListener("click", () => go("about"));
document.getElementById("crash").addEventListener("click", exportNotes);
document.getElementById("sync").addEventListener("click", sync);
document.getElementById("save").addEventListener("click", save);
document.getElementById("form-back").addEventListener("click", () => go("home"));
document.getElementById("saved-home").addEventListener("click", () => go("home"));
document.getElementById("about-back").addEventListener("click", () => go("home"));
window.addEventListener("hashchange", route);
route();
