// dermis view: controls, URL state, re-bakes and the orbit camera around the replayed pipeline.
//
// Two kinds of state: what the server bakes (profile, LUT geometry, translucency, probe, frame
// size, SSS width and taps: a change fetches a new bundle) and what the page applies itself
// (mode, split view, exposure, key light, camera: no request). Every control is a query parameter; the page
// writes only the ones the user changed, so a bare URL renders the scene exactly as
// `dermis render` does.

import GUI from "/lib/lil-gui.js";
import { Replayer, halfToFloat, normalize, parseBundle } from "/assets/replay.js";

const BAKE_KEYS = [
  "profile", "variance_scale", "burley_d", "lut_geometry", "translucency", "probe", "size",
  "sss_width", "sss_taps", "sss_kernel", "curvature", "shadows",
];
const PAGE_KEYS = ["mode", "split", "divider", "exposure", "intensity", "light_color", "light_az", "light_el", "orbit"];

const canvas = document.getElementById("frame");
const statsBox = document.getElementById("stats");
const errorBox = document.getElementById("error");
const lutCanvas = document.getElementById("lut");
const lutCaption = document.getElementById("lut-caption");

const view = {
  ready: false, // first frame drawn
  frames: 0,
  bakesApplied: 0,
  bakesRequested: 0,
  bakesDropped: 0,
  lastBakeMs: NaN,
  lastFrameMs: NaN,
  error: null,
};
window.dermisView = view;

function fail(error) {
  view.error = String(error && error.message ? error.message : error);
  errorBox.hidden = false;
  errorBox.textContent = view.error;
  console.error(error);
}

function degrees(radians) { return (radians * 180) / Math.PI; }
function radians(deg) { return (deg * Math.PI) / 180; }

// Direction towards the light from azimuth (about +y, from +z) and elevation, degrees.
function towards(az, el) {
  const a = radians(az);
  const e = radians(el);
  return [Math.cos(e) * Math.sin(a), Math.sin(e), Math.cos(e) * Math.cos(a)];
}

function angles(vector) {
  const v = normalize(vector);
  return [degrees(Math.atan2(v[0], v[2])), degrees(Math.asin(Math.max(-1, Math.min(1, v[1]))))];
}

// The colour picker shows sRGB; the scene's colours (and the shader's radiance) are linear.
function linearToHex(rgb) {
  const encode = (v) => Math.round(255 * Math.max(0, Math.min(1, v <= 0.0031308 ? 12.92 * v : 1.055 * v ** (1 / 2.4) - 0.055)));
  return "#" + rgb.map((v) => encode(v).toString(16).padStart(2, "0")).join("");
}

function hexToLinear(hex) {
  return [1, 3, 5].map((i) => {
    const v = parseInt(hex.slice(i, i + 2), 16) / 255;
    return v <= 0.04045 ? v / 12.92 : ((v + 0.055) / 1.055) ** 2.4;
  });
}

function readQuery(scene) {
  const query = new URLSearchParams(location.search);
  const state = { ...scene.defaults, mode: "preintegrated", split: "off", divider: 0.5, changed: new Set() };
  const light = scene.lights[0];
  if (light) {
    [state.light_az, state.light_el] = angles(light.direction.map((c) => -c));
    state.intensity = light.intensity;
    state.light_color = linearToHex(light.color);
  }
  state.exposure = scene.exposure;
  const offset = [0, 1, 2].map((i) => scene.camera.position[i] - scene.camera.target[i]);
  const [az, el] = angles(offset);
  state.orbit = [az, el, Math.hypot(...offset)];
  for (const key of [...BAKE_KEYS, ...PAGE_KEYS]) {
    if (!query.has(key)) continue;
    const text = query.get(key);
    state.changed.add(key);
    if (key === "orbit") state.orbit = text.split(",").map(Number);
    else if (key === "burley_d") state.burley_d = text.split(",").map(Number);
    else if (key === "translucency" || key === "shadows") state[key] = text === "1" || text === "true";
    else if (["size", "sss_taps"].includes(key)) state[key] = parseInt(text, 10);
    else if (["exposure", "intensity", "light_az", "light_el", "sss_width", "divider"].includes(key)) state[key] = Number(text);
    else state[key] = text;
  }
  if (!scene.modes.includes(state.mode)) throw new Error(`unknown mode ${state.mode}; use one of ${scene.modes.join(", ")}`);
  if (state.split !== "off" && !scene.modes.includes(state.split)) throw new Error(`unknown split mode ${state.split}`);
  state.divider = Math.max(0.02, Math.min(0.98, Number.isFinite(state.divider) ? state.divider : 0.5));
  return state;
}

function writeQuery(state) {
  const query = new URLSearchParams();
  for (const key of [...PAGE_KEYS, ...BAKE_KEYS]) {
    if (!state.changed.has(key) && key !== "mode") continue;
    let value = state[key];
    if (value === null) continue;
    if (key === "orbit" || key === "burley_d") value = value.map((v) => Number(v.toFixed(3))).join(",");
    else if (key === "translucency" || key === "shadows") value = value ? "1" : "0";
    else if (typeof value === "number") value = String(Number(value.toFixed(4)));
    query.set(key, value);
  }
  history.replaceState(null, "", `${location.pathname}?${query}`);
}

function bakeQuery(state) {
  const query = new URLSearchParams();
  for (const key of BAKE_KEYS) {
    const value = state[key];
    if (value === null) continue; // the profile's own parameters
    if (key === "burley_d") query.set(key, value.join(","));
    else query.set(key, key === "translucency" || key === "shadows" ? (value ? "1" : "0") : String(value));
  }
  return query.toString();
}

// The texture the current mode reads (pre-integrated LUT, else the SSS profile table), drawn
// beside the frame: clamped to [0, 1], sRGB-encoded for display.
function showTable(plan, state) {
  const label = state.mode === "ue4_preintegrated" ? "lut:ue4" : state.mode.startsWith("ssss") ? "sss" : `lut:${state.lut_geometry}`;
  const texture = plan.textures.find((t) => t.label === label && t.data);
  if (!texture) { lutCaption.textContent = ""; return; }
  const halves = new Uint16Array(plan.data, texture.offset, texture.bytes / 2);
  const rows = texture.height === 1 ? 32 : texture.height;
  lutCanvas.width = texture.width;
  lutCanvas.height = rows;
  const context = lutCanvas.getContext("2d");
  const image = context.createImageData(texture.width, rows);
  let peak = 0;
  for (let i = 0; i < halves.length; i++) peak = Math.max(peak, halfToFloat(halves[i]));
  const gain = texture.height === 1 ? 1 / Math.max(peak, 1e-30) : 1; // a profile table is shown relative to its peak
  const encode = (v) => 255 * (v <= 0.0031308 ? 12.92 * v : 1.055 * v ** (1 / 2.4) - 0.055);
  for (let y = 0; y < rows; y++) {
    const source = texture.height === 1 ? 0 : texture.height - 1 - y; // v = 0 (curvature 0) at the bottom
    for (let x = 0; x < texture.width; x++) {
      for (let c = 0; c < 4; c++) {
        const channel = Math.min(c, texture.channels - 1);
        const value = c === 3 ? 1 : halfToFloat(halves[(source * texture.width + x) * texture.channels + channel]) * gain;
        image.data[(y * texture.width + x) * 4 + c] = c === 3 ? 255 : Math.round(encode(Math.max(0, Math.min(1, value))));
      }
    }
  }
  context.putImageData(image, 0, 0);
  lutCaption.textContent = texture.height === 1
    ? "profile R(r) / A, relative to its peak (r = r_max u^2 across)"
    : `pre-integrated LUT (${label.slice(4)}): N.L across, curvature up`;
}

async function main() {
  const scene = await fetch("/api/scene").then((r) => r.json());
  const state = readQuery(scene);
  canvas.width = canvas.height = state.size;
  const replayer = new Replayer(canvas);
  view.replayer = replayer;
  view.state = state;
  await replayer.loadMeshes(scene.meshes);

  let latest = 0;
  let controller = null;
  let pending = false;

  function applyPageState() {
    const light = scene.lights[0];
    const lightChanged = ["intensity", "light_color", "light_az", "light_el"].some((k) => state.changed.has(k));
    const moved = state.changed.has("light_az") || state.changed.has("light_el");
    const color = state.changed.has("light_color") && /^#[0-9a-fA-F]{6}$/.test(state.light_color)
      ? hexToLinear(state.light_color) : light && light.color;
    replayer.setKeyLight(
      light && lightChanged ? { ...light, color, shadows: state.shadows } : null,
      moved ? towards(state.light_az, state.light_el).map((c) => -c) : null,
      state.intensity,
      scene.centre,
      scene.radius,
    );
    replayer.setExposure(state.changed.has("exposure") ? state.exposure : null);
    if (state.changed.has("orbit")) {
      const [az, el, distance] = state.orbit;
      const direction = towards(az, el);
      const target = scene.camera.target;
      replayer.setCamera({
        ...scene.camera,
        position: [0, 1, 2].map((i) => target[i] + direction[i] * distance),
      });
    } else replayer.setCamera(null);
  }

  function draw() {
    if (!replayer.plan) return;
    pending = false;
    applyPageState();
    try {
      if (state.split !== "off") {
        view.lastFrameMs = replayer.render(state.mode, [0, state.divider]);
        view.lastFrameMs += replayer.render(state.split, [state.divider, 1]);
        replayer.divider(state.divider);
      } else view.lastFrameMs = replayer.render(state.mode);
      showTable(replayer.plan, state);
    } catch (error) {
      fail(error);
      return;
    }
    view.frames += 1;
    view.ready = true;
    statsBox.textContent =
      `frame ${view.lastFrameMs.toFixed(1)} ms (wall time, read-back included)   ` +
      `re-bake ${Number.isNaN(view.lastBakeMs) ? "-" : view.lastBakeMs.toFixed(0) + " ms"}   ` +
      `bakes ${view.bakesApplied}`;
  }

  function redraw() {
    if (!pending) {
      pending = true;
      requestAnimationFrame(draw);
    }
  }
  view.redraw = draw;

  async function rebake() {
    const id = ++latest;
    if (controller) controller.abort();
    controller = new AbortController();
    const started = performance.now();
    view.bakesRequested += 1;
    try {
      const response = await fetch(`/api/bake?${bakeQuery(state)}`, { signal: controller.signal });
      if (!response.ok) throw new Error((await response.json()).error);
      const buffer = await response.arrayBuffer();
      if (id !== latest) { view.bakesDropped += 1; return; }
      const received = performance.now();
      const plan = parseBundle(buffer);
      if (canvas.width !== state.size) canvas.width = canvas.height = state.size;
      replayer.load(plan);
      replayer.gl.readPixels(0, 0, 1, 1, replayer.gl.RGBA, replayer.gl.UNSIGNED_BYTE, replayer.onePixel);
      const loaded = performance.now();
      view.lastBakeMs = loaded - started; // parameter change to every new texture on the GPU
      view.lastBake = { requestMs: received - started, uploadMs: loaded - received, bytes: buffer.byteLength };
      view.bakesApplied += 1;
      errorBox.hidden = true;
      draw();
    } catch (error) {
      if (error.name === "AbortError") { view.bakesDropped += 1; return; }
      fail(error);
    }
  }
  view.rebake = rebake;

  function changed(key, needsBake) {
    state.changed.add(key);
    writeQuery(state);
    if (needsBake) rebake();
    else redraw();
  }

  const gui = new GUI({ title: `dermis view: ${scene.name}` });
  const shading = gui.addFolder("Shading");
  shading.add(state, "mode", scene.modes).name("mode").onChange(() => changed("mode", false));
  const modes = ["off", ...scene.modes];
  shading.add(state, "split", modes).name("split: right side").onChange(() => changed("split", false));
  shading.add(state, "divider", 0.02, 0.98, 0.01).name("divider").onChange(() => changed("divider", false)).listen();
  shading.add(state, "exposure", -8, 8, 0.1).name("exposure (EV)").onChange(() => changed("exposure", false));
  const profile = gui.addFolder("Profile (re-bakes)");
  // The profile's own parameters (d'Eon's variances scaled, Burley's d per channel): shown for
  // the profiles that have them, reset to the profile's values when the profile changes.
  const own = () => scene.profile_parameters[state.profile];
  const params = { variance_scale: 1, d_r: 1, d_g: 1, d_b: 1 };
  const fromState = () => {
    params.variance_scale = state.variance_scale ?? own().variance_scale ?? 1;
    const d = state.burley_d ?? own().burley_d ?? [1, 1, 1];
    [params.d_r, params.d_g, params.d_b] = d;
  };
  fromState();
  const burleyChanged = () => {
    state.burley_d = [params.d_r, params.d_g, params.d_b];
    changed("burley_d", true);
  };
  const [vLow, vHigh] = scene.ranges.variance_scale;
  const [dLow, dHigh] = scene.ranges.burley_d;
  profile.add(state, "profile", scene.profiles).name("profile").onChange(() => {
    state.variance_scale = null;
    state.burley_d = null;
    state.changed.delete("variance_scale");
    state.changed.delete("burley_d");
    fromState();
    showParameters();
    changed("profile", true);
  });
  const parameterControls = {
    variance_scale: [profile.add(params, "variance_scale", vLow, vHigh, 0.01).name("variance scale").onFinishChange(() => {
      state.variance_scale = params.variance_scale;
      changed("variance_scale", true);
    })],
    burley_d: ["d_r", "d_g", "d_b"].map((key) => profile.add(params, key, dLow, dHigh, 0.01).name(`Burley d ${key[2]} (mm)`).onFinishChange(burleyChanged)),
  };
  const showParameters = () => {
    for (const [key, controls] of Object.entries(parameterControls)) {
      for (const control of controls) control.show(key in own()).updateDisplay();
    }
  };
  showParameters();
  profile.add(state, "lut_geometry", scene.lut_geometries).name("LUT geometry").onChange(() => changed("lut_geometry", true));
  profile.add(state, "translucency").name("translucency").onChange(() => changed("translucency", true));
  if (scene.probes.length > 1) profile.add(state, "probe", scene.probes).name("probe").onChange(() => changed("probe", true));
  profile.add(state, "sss_width", scene.ranges.sss_width[0], scene.ranges.sss_width[1], 0.05).name("SSS width").onFinishChange(() => changed("sss_width", true));
  profile.add(state, "sss_taps", scene.sss_taps).name("SSS taps").onChange(() => changed("sss_taps", true));
  profile.add(state, "sss_kernel", scene.sss_kernels).name("SSS kernel (ssss)").onChange(() => changed("sss_kernel", true));
  profile.add(state, "curvature", scene.curvature_sources).name("curvature source").onChange(() => changed("curvature", true));
  if (scene.lights.length) {
    const light = gui.addFolder(`Key light (${scene.lights[0].type})`);
    const sceneIntensity = scene.lights[0].intensity;
    light.add(state, "intensity", 0, 4 * sceneIntensity, sceneIntensity / 100).name("intensity").onChange(() => changed("intensity", false));
    light.addColor(state, "light_color").name("colour").onChange(() => changed("light_color", false));
    light.add(state, "shadows").name("shadows (re-bakes)").onChange(() => changed("shadows", true));
    if (scene.lights[0].type !== "point") {
      light.add(state, "light_az", -180, 180, 1).name("azimuth (deg)").onChange(() => changed("light_az", false)).listen();
      light.add(state, "light_el", -89, 89, 1).name("elevation (deg)").onChange(() => changed("light_el", false)).listen();
    }
  }
  gui.add({ reset: () => { location.search = ""; } }, "reset").name("reset view");
  gui.add({
    screenshot: () => {
      canvas.toBlob((blob) => {
        const link = document.createElement("a");
        link.href = URL.createObjectURL(blob);
        link.download = `dermis-${scene.name}-${state.mode}.png`;
        link.click();
        setTimeout(() => URL.revokeObjectURL(link.href), 10_000);
      }, "image/png");
    },
  }, "screenshot").name("screenshot (PNG)");
  gui.add({
    kit: () => {
      // The files `dermis bake kit` writes for the current profile (and its parameters), zipped.
      const link = document.createElement("a");
      link.href = `/api/kit?${bakeQuery(state)}`;
      link.download = `dermis-kit-${state.profile}.zip`;
      link.click();
    },
  }, "kit").name("export kit (zip)");

  // Orbit (drag), key light (shift + drag), zoom (wheel).
  let drag = null;
  canvas.addEventListener("pointerdown", (event) => {
    const box = canvas.getBoundingClientRect();
    const onDivider = state.split !== "off" && Math.abs(event.clientX - box.left - state.divider * box.width) < 6;
    drag = { x: event.clientX, y: event.clientY, light: event.shiftKey, divider: onDivider, box };
    canvas.setPointerCapture(event.pointerId);
  });
  canvas.addEventListener("pointermove", (event) => {
    if (!drag) return;
    const dx = event.clientX - drag.x;
    const dy = event.clientY - drag.y;
    drag.x = event.clientX;
    drag.y = event.clientY;
    if (drag.divider) {
      state.divider = Math.max(0.02, Math.min(0.98, (event.clientX - drag.box.left) / drag.box.width));
      changed("divider", false);
    } else if (drag.light && scene.lights.length && scene.lights[0].type !== "point") {
      state.light_az -= dx * 0.5;
      state.light_el = Math.max(-89, Math.min(89, state.light_el + dy * 0.5));
      state.changed.add("light_az");
      changed("light_el", false);
    } else {
      state.orbit[0] -= dx * 0.4;
      state.orbit[1] = Math.max(-85, Math.min(85, state.orbit[1] + dy * 0.4));
      changed("orbit", false);
    }
  });
  canvas.addEventListener("pointerup", () => { drag = null; });
  canvas.addEventListener("wheel", (event) => {
    event.preventDefault();
    const near = scene.camera.near * 1.5;
    const far = scene.camera.far * 0.6;
    state.orbit[2] = Math.max(near, Math.min(far, state.orbit[2] * Math.exp(event.deltaY * 0.001)));
    changed("orbit", false);
  }, { passive: false });

  writeQuery(state);
  await rebake();
}

main().catch(fail);
