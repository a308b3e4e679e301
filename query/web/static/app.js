// The catalogue browser: a paged grid, a sample's page with its nearest matches and previews,
// search by photo. Talks to textile-web's JSON API (docs/web.md); no framework, no build step.
"use strict";

const PAGE_SIZE = 24;
const MATCHES = 8;
const $ = (id) => document.getElementById(id);
const state = { sample: null, matches: [], selected: null, light: { x: -0.41, y: -0.41 } };

// fetch, with the API's JSON error body ({"error", "code"}) turned into a thrown Error.
async function api(path, options = {}) {
  const response = await fetch(path, options);
  if (!response.ok) {
    let message = `${response.status} ${response.statusText}`;
    try {
      const body = await response.json();
      message = `${response.status} ${body.code || ""}: ${body.error || message}`;
    } catch (_) { /* not JSON: keep the status line */ }
    throw new Error(message);
  }
  return response;
}

function setStatus(text, kind = "") {
  const status = $("status");
  status.textContent = text;
  status.className = "status " + kind;
}

function show(view) {
  for (const id of ["grid-view", "sample-view", "upload-view"]) $(id).hidden = id !== view;
}

function thumbUrl(id, size = 160) {
  return `/api/samples/${encodeURIComponent(id)}/thumbnail?size=${size}`;
}

function navigate(search) {
  history.pushState(null, "", search || "/");
  route();
}

function route() {
  const params = new URLSearchParams(location.search);
  if (params.get("sample")) showSample(params.get("sample"));
  else showGrid(Math.max(0, parseInt(params.get("offset") || "0", 10) || 0));
}

// The grid: one page of samples, each a thumbnail rendered by the render service.
async function showGrid(offset) {
  show("grid-view");
  setStatus("Loading the catalogue…", "busy");
  const grid = $("grid");
  grid.replaceChildren();
  try {
    const page = await (await api(`/api/samples?offset=${offset}&limit=${PAGE_SIZE}`)).json();
    const total = Number(page.total);
    for (const sample of page.samples) {
      const card = document.createElement("li");
      card.className = "card";
      card.dataset.sampleId = sample.id;
      const img = document.createElement("img");
      img.className = "thumb";
      img.loading = "lazy";
      img.alt = sample.id;
      img.src = thumbUrl(sample.id);
      const caption = document.createElement("div");
      caption.className = "caption";
      caption.textContent = `${sample.id} · ${sample.class_name}`;
      card.append(img, caption);
      card.addEventListener("click", () => navigate(`?sample=${encodeURIComponent(sample.id)}`));
      grid.append(card);
    }
    const last = Math.min(offset + page.samples.length, total);
    $("range").textContent = total ? `samples ${offset + 1}–${last} of ${total}` : "the catalogue is empty";
    $("prev").disabled = offset === 0;
    $("next").disabled = last >= total;
    $("prev").onclick = () => navigate(`?offset=${Math.max(0, offset - PAGE_SIZE)}`);
    $("next").onclick = () => navigate(`?offset=${offset + PAGE_SIZE}`);
    setStatus("");
  } catch (error) {
    setStatus(`Could not load the catalogue: ${error.message}`, "error");
  }
}

function matchElement(match, onClick) {
  const item = document.createElement("li");
  item.className = "match";
  item.dataset.matchId = match.id;
  const img = document.createElement("img");
  img.alt = match.id;
  img.src = thumbUrl(match.id, 64);
  const text = document.createElement("div");
  const name = document.createElement("strong");
  name.textContent = match.id;
  const figures = document.createElement("div");
  figures.className = "figures";
  figures.textContent = `${match.class_name} · distance ${Number(match.distance).toFixed(4)} · ` +
    `turned ${Number(match.rotation_deg).toFixed(1)}°`;
  text.append(name, figures);
  item.append(img, text);
  item.addEventListener("click", () => onClick(match, item));
  return item;
}

// A sample's page: its metadata, its nearest matches, the previews.
async function showSample(id) {
  show("sample-view");
  state.sample = id;
  state.selected = null;
  $("sample-id").textContent = id;
  $("sample-meta").textContent = "";
  $("sample-thumb").src = thumbUrl(id, 120);
  const list = $("matches");
  list.replaceChildren();
  setStatus(`Loading ${id} and searching for its nearest matches…`, "busy");
  renderPreview();
  try {
    const searchBody = JSON.stringify({ sample_id: id, k: MATCHES, exclude_self: true });
    const [sample, result] = await Promise.all([
      api(`/api/samples/${encodeURIComponent(id)}`).then((r) => r.json()),
      api("/api/search", { method: "POST", headers: { "Content-Type": "application/json" }, body: searchBody })
        .then((r) => r.json()),
    ]);
    if (state.sample !== id) return;  // another page was opened meanwhile
    $("sample-meta").textContent = `class ${sample.class_name} · ${sample.width}×${sample.height} px · ` +
      `${sample.lights} lights · ${sample.has_geometry ? "with" : "without"} geometry`;
    state.matches = result.matches;
    for (const match of result.matches) list.append(matchElement(match, selectMatch));
    if (result.matches.length) selectMatch(result.matches[0], list.firstElementChild);
    setStatus(`${result.matches.length} nearest matches (${result.method || "fused"} ranking, ` +
      `${Number(result.stats.search_ms).toFixed(1)} ms)`);
  } catch (error) {
    setStatus(`Could not open ${id}: ${error.message}`, "error");
  }
}

function selectMatch(match, element) {
  state.selected = match;
  for (const item of document.querySelectorAll("#matches .match")) item.classList.remove("selected");
  element.classList.add("selected");
  $("pair-title").textContent = `Side by side with ${match.id}, turned ${Number(match.rotation_deg).toFixed(1)}°`;
  renderPair();
}

function lightDirection() {
  const { x, y } = state.light;
  const z = Math.sqrt(Math.max(0.04, 1 - x * x - y * y));
  return { type: "DIRECTIONAL", x, y, z };
}

// Renders `request` into a frame: an overlay while it runs, the error in the frame when it
// fails; a later render supersedes an earlier one still running.
async function renderInto(frameId, request) {
  const frame = $(frameId);
  const img = frame.querySelector("img");
  const overlay = frame.querySelector(".overlay");
  const ticket = (frame.ticket || 0) + 1;
  frame.ticket = ticket;
  frame.dataset.state = "loading";
  overlay.hidden = false;
  frame.querySelector(".error-box")?.remove();
  try {
    const response = await api("/api/render", {
      method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify(request) });
    const blob = await response.blob();
    if (frame.ticket !== ticket) return;
    if (img.src.startsWith("blob:")) URL.revokeObjectURL(img.src);
    img.src = URL.createObjectURL(blob);
    await img.decode().catch(() => {});
    frame.dataset.state = "ready";
    frame.dataset.renders = String(Number(frame.dataset.renders || 0) + 1);
  } catch (error) {
    if (frame.ticket !== ticket) return;
    const box = document.createElement("div");
    box.className = "error-box";
    box.textContent = `Render failed: ${error.message}`;
    frame.append(box);
    frame.dataset.state = "error";
  } finally {
    if (frame.ticket === ticket) overlay.hidden = true;
  }
}

function view(width, height) {
  return { sample_id: state.sample, geometry: $("geometry").value, mode: $("mode").value,
           lights: [lightDirection()], width, height };
}

function renderPreview() {
  if (state.sample) renderInto("preview-frame", view(384, 384));
}

// The side-by-side image is two panels of the view's size.
function renderPair() {
  if (!state.sample || !state.selected) return;
  renderInto("pair-frame", { ...view(320, 320), match_id: state.selected.id,
                             rotation_deg: state.selected.rotation_deg });
}

// The light pad: the dot is the light's direction seen from above (x right, y up); dragging
// moves it, releasing renders again.
function placeDot() {
  $("light-dot").style.left = `${50 + state.light.x * 50}%`;
  $("light-dot").style.top = `${50 - state.light.y * 50}%`;
  const d = lightDirection();
  $("light-text").textContent = `light (${d.x.toFixed(2)}, ${d.y.toFixed(2)}, ${d.z.toFixed(2)})`;
}

function setupLightPad() {
  const pad = $("light-pad");
  let dragging = false;
  const move = (event) => {
    const box = pad.getBoundingClientRect();
    const r = box.width / 2;
    let x = (event.clientX - box.left - r) / r, y = -(event.clientY - box.top - r) / r;
    const length = Math.hypot(x, y);
    if (length > 0.98) { x *= 0.98 / length; y *= 0.98 / length; }
    state.light = { x, y };
    placeDot();
  };
  pad.addEventListener("pointerdown", (event) => {
    dragging = true;
    pad.setPointerCapture?.(event.pointerId);
    move(event);
  });
  pad.addEventListener("pointermove", (event) => { if (dragging) move(event); });
  const release = (event) => {
    if (!dragging) return;
    dragging = false;
    move(event);
    renderPreview();
    renderPair();
  };
  pad.addEventListener("pointerup", release);
  pad.addEventListener("pointercancel", release);
  placeDot();
}

// Search by photo: the file's bytes as the multipart form's `image`.
async function searchPhoto(file) {
  if (!file) return;
  show("upload-view");
  history.pushState(null, "", "/?upload");
  const list = $("upload-matches");
  list.replaceChildren();
  setStatus(`Searching for cloths like ${file.name}…`, "busy");
  const form = new FormData();
  form.append("image", file, file.name);
  form.append("k", String(MATCHES));
  try {
    const result = await (await api("/api/search", { method: "POST", body: form })).json();
    for (const match of result.matches)
      list.append(matchElement(match, (m) => navigate(`?sample=${encodeURIComponent(m.id)}`)));
    setStatus(`${result.matches.length} matches for ${file.name}`);
  } catch (error) {
    setStatus(`Search by ${file.name} failed: ${error.message}`, "error");
  }
}

function setupUpload() {
  const drop = $("drop");
  $("upload").addEventListener("change", (event) => searchPhoto(event.target.files[0]));
  drop.addEventListener("dragover", (event) => { event.preventDefault(); drop.classList.add("over"); });
  drop.addEventListener("dragleave", () => drop.classList.remove("over"));
  drop.addEventListener("drop", (event) => {
    event.preventDefault();
    drop.classList.remove("over");
    searchPhoto(event.dataTransfer.files[0]);
  });
}

$("home").addEventListener("click", (event) => { event.preventDefault(); navigate("/"); });
$("geometry").addEventListener("change", () => { renderPreview(); renderPair(); });
$("mode").addEventListener("change", () => { renderPreview(); renderPair(); });
window.addEventListener("popstate", route);
setupLightPad();
setupUpload();
route();
