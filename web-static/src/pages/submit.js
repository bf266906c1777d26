// #/submit: a job spec from a bundled example, a previous job, a file or pasted text; the form's
// fields (name, user-model presets, level, repetitions, planner, eye frames) edit that spec, and what is sent
// is exactly the spec text. The API's validation errors appear next to the field each JSON pointer
// names, and all of them in a list at the top.
import { api, ApiError } from '../api.js';
import { announce, clear, h } from '../dom.js';

const PLANNERS = ['rrt-connect', 'rrt', 'prm', 'none'];

function field(id, label, control, help) {
  return h('div', { class: 'field', dataset: { field: id } },
    h('label', { for: id }, label), control,
    help ? h('p', { class: 'help', id: `${id}-help` }, help) : null,
    h('p', { class: 'field-error', id: `${id}-error` }));
}

export async function submitPage({ root, query }) {
  document.title = 'Submit a job · veritas';
  const [examples, presets, jobs] = await Promise.all([api('/examples'), api('/presets/user-models'), api('/jobs?limit=50')]);

  const exampleSelect = h('select', { id: 'example', 'aria-describedby': 'example-help' },
    h('option', { value: '' }, '— choose an example —'),
    examples.examples.map((e) => h('option', { value: e.name }, e.name)));
  const previousSelect = h('select', { id: 'previous', 'aria-describedby': 'previous-help' },
    h('option', { value: '' }, '— choose a job —'),
    jobs.jobs.map((j) => h('option', { value: j.id }, `${j.name} (${j.status}, ${new Date(j.created_at).toLocaleString()})`)));
  const fileInput = h('input', { id: 'spec-file', type: 'file', accept: '.json,application/json', 'aria-describedby': 'spec-file-help' });
  const nameInput = h('input', { id: 'name', type: 'text', autocomplete: 'off', 'aria-describedby': 'name-error' });
  const levelSelect = h('select', { id: 'level', 'aria-describedby': 'level-help level-error' },
    h('option', { value: '' }, '— as in the spec —'),
    h('option', { value: '0' }, '0 — postures only'), h('option', { value: '1' }, '1 — kinematic'), h('option', { value: '2' }, '2 — dynamic (ODE)'));
  const repsInput = h('input', { id: 'repetitions', type: 'number', min: '1', step: '1', inputmode: 'numeric', 'aria-describedby': 'repetitions-help repetitions-error' });
  const plannerSelect = h('select', { id: 'planner', 'aria-describedby': 'planner-error' },
    h('option', { value: '' }, '— as in the spec —'), PLANNERS.map((p) => h('option', { value: p }, p)));
  // Eye frames: params.vision (docs/senses.md, "Frames"); the interval in seconds of simulated time.
  const visionBox = h('input', { type: 'checkbox', id: 'vision', 'aria-describedby': 'vision-help' });
  const framesEvery = h('input', { id: 'frames_every', type: 'number', min: '0.01', step: 'any', value: '1', inputmode: 'decimal', disabled: true,
    'aria-describedby': 'frames_every-help frames_every-error' });
  const visionField = h('fieldset', { class: 'field', dataset: { field: 'frames_every' } },
    h('legend', {}, 'Eye frames'),
    h('div', { class: 'check' }, visionBox, h('label', { for: 'vision' }, 'Record what the user sees')),
    h('p', { class: 'help', id: 'vision-help' }, 'Each eye\'s view through the user\'s vision, stored as images (320 × 240 unless the spec\'s params.vision says otherwise).'),
    h('label', { for: 'frames_every' }, 'Every (seconds of simulated time)'), framesEvery,
    h('p', { class: 'help', id: 'frames_every-help' }, 'More often means more images to render and store.'),
    h('p', { class: 'field-error', id: 'frames_every-error' }));
  const presetBoxes = presets.presets.map((p) => {
    const id = `preset-${p.name}`;
    return h('div', { class: 'check' }, h('input', { type: 'checkbox', id, value: p.name, dataset: { preset: p.name } }),
      h('label', { for: id }, p.name), p.description ? h('span', { class: 'help' }, ` — ${p.description}`) : null);
  });
  const presetsSet = h('fieldset', { class: 'field', id: 'user_models', dataset: { field: 'user_models' }, 'aria-describedby': 'user_models-error' },
    h('legend', {}, 'User models (presets)'),
    h('p', { class: 'help' }, 'Checked presets run as they are; user models of your own in the spec are kept.'),
    h('div', { class: 'checks' }, presetBoxes),
    h('p', { class: 'field-error', id: 'user_models-error' }));
  const specArea = h('textarea', { id: 'spec', rows: '18', spellcheck: 'false', autocomplete: 'off', 'aria-describedby': 'spec-help spec-error', class: 'code' });
  const summary = h('div', { class: 'error-summary', id: 'error-summary', tabindex: '-1', hidden: true });
  const result = h('div', { role: 'status', class: 'submit-result' });
  const submitButton = h('button', { type: 'submit', id: 'submit-job' }, 'Submit the job');

  const form = h('form', { class: 'submit-form', novalidate: true, onsubmit: (e) => { e.preventDefault(); submit(); } },
    h('h1', {}, 'Submit a job'),
    summary,
    h('section', { class: 'card', 'aria-labelledby': 'start-heading' },
      h('h2', { id: 'start-heading' }, '1. Start from'),
      h('div', { class: 'row' },
        field('example', 'A bundled example', exampleSelect, 'Loads the example\'s job spec below.'),
        field('previous', 'A previous job', previousSelect, 'Loads the spec that job was submitted with.'),
        field('spec-file', 'A job spec file', fileInput, 'A JSON file (CONTRACT §5).'))),
    h('section', { class: 'card', 'aria-labelledby': 'settings-heading' },
      h('h2', { id: 'settings-heading' }, '2. Settings'),
      h('div', { class: 'row' },
        field('name', 'Job name', nameInput),
        field('level', 'Simulation level', levelSelect, 'Level 1 is quick; level 2 simulates forces.'),
        field('repetitions', 'Repetitions per user model', repsInput, 'Runs = user models × repetitions.'),
        field('planner', 'Motion planner', plannerSelect)),
      visionField,
      presetsSet),
    h('section', { class: 'card', 'aria-labelledby': 'spec-heading' },
      h('h2', { id: 'spec-heading' }, '3. The job spec'),
      field('spec', 'Job spec (JSON)', specArea, 'Paste a spec or edit the one loaded; the settings above change it too. This text is what is sent.')),
    h('p', {}, submitButton), result);
  root.append(form, assetSection());

  // "preset:NAME" or {"preset": NAME, ...}: the preset's name; a user model of one's own: null.
  const presetOf = (u) => (typeof u === 'string' ? u.replace(/^preset:/, '') : (u && typeof u.preset === 'string' ? u.preset : null));
  // The spec text is the one truth; the fields are views and editors of parts of it.
  function parsed() { try { return JSON.parse(specArea.value); } catch { return null; } }
  function fromSpec() {
    const spec = parsed();
    if (!spec || typeof spec !== 'object') return;
    nameInput.value = typeof spec.name === 'string' ? spec.name : '';
    const p = spec.params ?? {};
    levelSelect.value = [0, 1, 2].includes(p.level) ? String(p.level) : '';
    repsInput.value = Number.isInteger(p.repetitions) ? String(p.repetitions) : '';
    plannerSelect.value = PLANNERS.includes(p.planner) ? p.planner : '';
    const v = p.vision && typeof p.vision === 'object' ? p.vision : null;
    visionBox.checked = !!v && (v.frames_every_s ?? 1) > 0;
    if (visionBox.checked) framesEvery.value = String(v.frames_every_s ?? 1);
    framesEvery.disabled = !visionBox.checked;
    const used = new Set((spec.user_models ?? []).map(presetOf).filter(Boolean));
    for (const box of form.querySelectorAll('[data-preset]')) box.checked = used.has(box.dataset.preset);
  }
  function toSpec() {
    const spec = parsed();
    if (!spec || typeof spec !== 'object' || Array.isArray(spec)) return;
    if (nameInput.value) spec.name = nameInput.value;
    spec.params = spec.params ?? {};
    if (levelSelect.value !== '') spec.params.level = Number(levelSelect.value);
    if (repsInput.value !== '') spec.params.repetitions = Number(repsInput.value);
    if (plannerSelect.value !== '') spec.params.planner = plannerSelect.value;
    framesEvery.disabled = !visionBox.checked;
    if (visionBox.checked) {
      // The field's text as typed (a bad number is the API's to refuse, at its pointer).
      const every = framesEvery.value.trim() === '' ? 1 : Number(framesEvery.value);
      const had = spec.params.vision && typeof spec.params.vision === 'object' ? spec.params.vision : {};
      spec.params.vision = { ...had, frames_every_s: Number.isFinite(every) ? every : framesEvery.value };
    } else {
      delete spec.params.vision;
    }
    // In the spec's order: a checked preset stays (with its own avatar, if it has one), an
    // unchecked one goes, user models of one's own stay; newly checked presets come last.
    const checked = new Set([...form.querySelectorAll('[data-preset]')].filter((b) => b.checked).map((b) => b.dataset.preset));
    const kept = (spec.user_models ?? []).filter((u) => { const p = presetOf(u); return p === null || checked.has(p); });
    const present = new Set(kept.map(presetOf));
    spec.user_models = [...kept, ...[...checked].filter((p) => !present.has(p)).map((p) => `preset:${p}`)];
    specArea.value = JSON.stringify(spec, null, 2);
  }
  function setSpec(spec) { specArea.value = JSON.stringify(spec, null, 2); fromSpec(); clearErrors(); }

  for (const el of [nameInput, levelSelect, repsInput, plannerSelect, visionBox, framesEvery]) el.addEventListener('change', toSpec);
  for (const el of form.querySelectorAll('[data-preset]')) el.addEventListener('change', toSpec);
  specArea.addEventListener('change', fromSpec);
  exampleSelect.addEventListener('change', async () => {
    if (!exampleSelect.value) return;
    setSpec(await api(`/examples/${encodeURIComponent(exampleSelect.value)}`));
    announce(`Example ${exampleSelect.value} loaded.`);
  });
  previousSelect.addEventListener('change', async () => {
    if (!previousSelect.value) return;
    setSpec(await api(`/jobs/${encodeURIComponent(previousSelect.value)}/spec`));
    announce('The previous job\'s spec is loaded.');
  });
  fileInput.addEventListener('change', async () => {
    const file = fileInput.files?.[0];
    if (!file) return;
    specArea.value = await file.text();
    fromSpec();
    announce(`${file.name} loaded.`);
  });

  function clearErrors() {
    summary.hidden = true;
    clear(summary);
    for (const p of form.querySelectorAll('.field-error')) p.textContent = '';
    for (const el of form.querySelectorAll('[aria-invalid]')) el.removeAttribute('aria-invalid');
  }

  // Which field a JSON pointer names: the settings' own fields, else the spec text.
  function fieldOf(pointer) {
    if (pointer === '/name') return 'name';
    if (pointer === '/params/level' || pointer.startsWith('/params/level/')) return 'level';
    if (pointer === '/params/repetitions') return 'repetitions';
    if (pointer === '/params/planner') return 'planner';
    if (pointer === '/params/vision' || pointer === '/params/vision/frames_every_s') return 'frames_every';
    if (pointer === '/user_models' || /^\/user_models\/\d+$/.test(pointer)) return 'user_models';
    return 'spec';
  }

  function showErrors(err) {
    clearErrors();
    const errors = err.errors?.length ? err.errors : [{ pointer: '', message: err.message }];
    const byField = new Map();
    for (const e of errors) {
      const f = fieldOf(e.pointer ?? '');
      if (!byField.has(f)) byField.set(f, []);
      byField.get(f).push(e);
    }
    for (const [f, list] of byField) {
      const p = form.querySelector(`#${f}-error`);
      p.replaceChildren(...list.map((e) => h('span', { class: 'error-line' },
        h('span', { class: 'visually-hidden' }, 'Error: '), e.pointer ? h('code', {}, e.pointer) : null, e.pointer ? ' ' : null, e.message)));
      const control = form.querySelector(`#${f}`);
      control?.setAttribute('aria-invalid', 'true');
    }
    summary.append(h('div', {},
      h('h2', {}, `${err.status === 422 ? 'The job spec has' : 'The server refused the job:'} ${errors.length} error${errors.length === 1 ? '' : 's'}`),
      err.problem?.title ? h('p', {}, `${err.status} ${err.problem.title}${err.problem.detail ? ` — ${err.problem.detail}` : ''}`) : null,
      h('ul', {}, errors.map((e) => h('li', {},
        h('a', { href: `#${fieldOf(e.pointer ?? '')}`, onclick: (ev) => { ev.preventDefault(); form.querySelector(`#${fieldOf(e.pointer ?? '')}`)?.focus(); } },
          e.pointer ? h('code', {}, e.pointer) : 'the document'), ': ', e.message)))));
    summary.hidden = false;
    summary.focus();
  }

  async function submit() {
    clearErrors();
    clear(result);
    if (!specArea.value.trim()) {
      showErrors(new ApiError(0, { title: 'No spec', errors: [{ pointer: '', message: 'load an example, a previous job or a file, or paste a spec' }] }));
      return;
    }
    submitButton.disabled = true;
    try {
      const job = await api('/jobs', { method: 'POST', body: specArea.value });
      announce(`Job ${job.name} queued.`);
      window.location.hash = `#/jobs/${encodeURIComponent(job.id)}`;
    } catch (err) {
      if (err instanceof ApiError) showErrors(err);
      else result.textContent = `Could not submit: ${err.message}`;
    } finally {
      submitButton.disabled = false;
    }
  }

  const from = query.get('from');
  if (from) {
    previousSelect.value = from;
    setSpec(await api(`/jobs/${encodeURIComponent(from)}/spec`));
  }
}

const FORMATS = ['obj', 'stl', 'gltf', 'glb', 'fbx', 'dae', 'ply'];

/// Mesh assets (POST /api/v1/assets): upload a file, then name its id in the spec
/// ({"mesh":{"asset":ID}} for an object, "avatar":{"mesh":ID} for a skinned avatar).
function assetSection() {
  const file = h('input', { id: 'asset-file', type: 'file', accept: FORMATS.map((f) => `.${f}`).join(','), 'aria-describedby': 'asset-file-help' });
  const name = h('input', { id: 'asset-name', type: 'text', autocomplete: 'off' });
  const status = h('div', { id: 'asset-status', role: 'status' });
  const tbody = h('tbody');
  const table = h('table', { class: 'data', id: 'assets' },
    h('caption', {}, 'Your mesh assets'),
    h('thead', {}, h('tr', {}, ['Name', 'Id (for the spec)', 'Vertices', 'Triangles'].map((c) => h('th', { scope: 'col' }, c)))), tbody);
  async function list() {
    const { assets } = await api('/assets');
    clear(tbody).append(...assets.map((a) => h('tr', { dataset: { asset: a.id } },
      h('th', { scope: 'row' }, a.name), h('td', {}, h('code', {}, a.id)), h('td', {}, String(a.vertices ?? '—')), h('td', {}, String(a.triangles ?? '—')))));
    table.hidden = assets.length === 0;
  }
  file.addEventListener('change', () => { if (file.files?.[0] && !name.value) name.value = file.files[0].name.replace(/\.[^.]+$/, ''); });
  const form = h('form', { class: 'card', 'aria-labelledby': 'assets-heading', onsubmit: async (e) => {
    e.preventDefault();
    const f = file.files?.[0];
    const format = f?.name.split('.').pop().toLowerCase();
    if (!f || !FORMATS.includes(format)) { status.textContent = `Choose a mesh file (${FORMATS.join(', ')}).`; return; }
    status.textContent = 'Uploading…';
    try {
      const q = new URLSearchParams({ name: name.value || f.name, format });
      const a = await api(`/assets?${q}`, { method: 'POST', body: f, headers: { 'Content-Type': 'application/octet-stream' } });
      status.replaceChildren(h('span', {}, `Uploaded ${a.name}: `, h('code', {}, a.id), ` (${a.vertices} vertices, ${a.triangles} triangles).`));
      announce(`Mesh ${a.name} uploaded.`);
      await list();
    } catch (err) {
      status.replaceChildren(h('span', { class: 'field-error' }, `The mesh was refused (${err.status}): ${err.message}`));
    }
  } },
  h('h2', { id: 'assets-heading' }, 'Mesh assets (optional)'),
  h('p', { class: 'help' }, 'Upload a mesh, then use its id in the spec: an object\'s shape {"mesh":{"asset":"ID"}}, or the avatar\'s "mesh".'),
  h('div', { class: 'row' },
    h('div', { class: 'field' }, h('label', { for: 'asset-file' }, 'Mesh file'), file, h('p', { class: 'help', id: 'asset-file-help' }, FORMATS.join(', '))),
    h('div', { class: 'field' }, h('label', { for: 'asset-name' }, 'Asset name'), name)),
  h('p', {}, h('button', { type: 'submit', class: 'secondary' }, 'Upload the mesh')),
  status, table);
  list().catch(() => {});
  return form;
}
