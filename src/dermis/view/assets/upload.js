// Uploading a profile or a scene file to the server (docs/viewer-api.md: the raw file as the
// body, its name in the query; the server parses it in memory and answers with an id).

async function post(route, file) {
  const response = await fetch(`api/upload/${route}?name=${encodeURIComponent(file.name)}`, { method: "POST", body: file, headers: { "X-Dermis-Request": "1" } });
  const answer = await response.json().catch(() => ({ error: `HTTP ${response.status}` }));
  if (!response.ok) throw new Error(`${file.name}: ${answer.error}`);
  return answer;
}

// A hidden file input that `choose()` opens; `onFile(file)` gets the chosen file.
function picker(accept, onFile) {
  const input = document.createElement("input");
  input.type = "file";
  input.accept = accept;
  input.hidden = true;
  input.addEventListener("change", () => {
    if (input.files.length) onFile(input.files[0]);
    input.value = ""; // the same file chosen again uploads again
  });
  document.body.append(input);
  return input;
}

export const PROFILE_SUFFIXES = ".json,.csv";
export const SCENE_SUFFIXES = ".toml,.glb,.gltf,.obj";

// upload.profile(file) -> {id, name, kind, parameters, profiles}; upload.scene(file) -> {id, scene}.
export const upload = {
  profile: (file) => post("profile", file),
  scene: (file) => post("scene", file),
};

// Inputs for the two kinds of file; the callbacks get the chosen File.
export function filePickers(onProfile, onScene) {
  return { profile: picker(PROFILE_SUFFIXES, onProfile), scene: picker(SCENE_SUFFIXES, onScene) };
}
