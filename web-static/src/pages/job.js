// #/jobs/{id}: the job's state and progress; while it runs, the 3D view driven by the WebSocket
// step stream and the task tree as its states change; when it has finished, the results: per
// user model success and durations, the five metrics at the six body locations (charts with their
// tables), the failures with their reasons, the runs, and CSV, BVH and glTF downloads. A job that
// records eye frames shows the latest of each eye live, and a gallery of a chosen run's frames.
import { api, download, streamUrl } from '../api.js';
import { announce, clear, fmt, h, pct, progressBar, statusBadge, updateProgress } from '../dom.js';
import { METRICS, metricFigure, seriesFigure } from '../charts.js';
import { SceneView } from '../scene3d.js';
import { parseBvh, poseAt } from '../bvh.js';
import { LiveEyes, framesGallery, noFramesNote, recordsFrames } from '../eyes.js';
import { exclusionSection } from '../exclusion.js';
import { pagedTable } from '../paged.js';

const terminal = (s) => s === 'succeeded' || s === 'failed' || s === 'cancelled';

/// Runs fn at most once at a time: a call made while one runs is answered by one more run after
/// it (so its answer is never older than the call), however many calls came meanwhile.
function coalesced(fn) {
  let running = null;
  let queued = null;
  const call = () => {
    if (!running) { running = fn().finally(() => { running = null; }); return running; }
    if (!queued) queued = running.catch(() => {}).then(() => { queued = null; return call(); });
    return queued;
  };
  return call;
}

const STATE_SYMBOL = { NotStarted: '○', Running: '▶', Succeeded: '✓', Failed: '✗' };

function taskTree(states) {
  // states: Map path -> {state, t, message}; the tree from the paths' segments.
  const root = { children: new Map() };
  for (const path of states.keys()) {
    let node = root;
    const parts = path.split('/');
    parts.forEach((name, i) => {
      const p = parts.slice(0, i + 1).join('/');
      if (!node.children.has(name)) node.children.set(name, { name, path: p, children: new Map() });
      node = node.children.get(name);
    });
  }
  const render = (node) => h('ul', {}, [...node.children.values()].map((c) => {
    const s = states.get(c.path);
    const state = s?.state ?? 'NotStarted';
    return h('li', { dataset: { task: c.path, state } },
      h('span', { class: `task-state state-${state}` }, h('span', { 'aria-hidden': 'true' }, STATE_SYMBOL[state] ?? '?'), ` ${c.name}: `, h('strong', {}, state)),
      s?.t !== undefined ? h('span', { class: 'help' }, ` at ${fmt(s.t, 3)} s`) : null,
      s?.message ? h('span', { class: 'help' }, ` — ${s.message}`) : null,
      c.children.size ? render(c) : null);
  }));
  return render(root);
}

export async function jobPage({ root, onCleanup }, id) {
  let job = await api(`/jobs/${encodeURIComponent(id)}`);
  // A finished job's results and runs are asked for at once, so that the server answers them
  // while the page builds the 3D view (a WebGL context is slow to make on a software renderer).
  let early = job.status === 'succeeded'
    ? Promise.all([api(`/jobs/${encodeURIComponent(id)}/results`), api(`/jobs/${encodeURIComponent(id)}/runs`)])
    : null;
  early?.catch(() => {});  // its error, if any, is shown when the results are
  const [spec, skeleton] = await Promise.all([api(`/jobs/${encodeURIComponent(id)}/spec`), api('/skeleton')]);
  document.title = `${job.name} · veritas`;
  const finishedAtLoad = terminal(job.status);
  performance.mark('veritas:job-fetched');

  const badge = h('span', {}, statusBadge(job.status));
  const bar = progressBar(job.progress.fraction, 'Progress of the job');
  const runsText = h('span', { class: 'help' });
  const errorText = h('p', { class: 'field-error', role: 'alert' });
  const cancelButton = h('button', { type: 'button', class: 'secondary', onclick: async () => {
    try { await api(`/jobs/${id}/cancel`, { method: 'POST' }); announce('Cancel requested.'); await refresh(); } catch (e) { errorText.textContent = e.message; }
  } }, 'Cancel the job');
  const deleteButton = h('button', { type: 'button', class: 'danger', onclick: async () => {
    if (!window.confirm(`Delete job "${job.name}" and all its results?`)) return;
    try { await api(`/jobs/${id}`, { method: 'DELETE' }); announce('Job deleted.'); window.location.hash = '#/jobs'; } catch (e) { errorText.textContent = e.message; }
  } }, 'Delete');

  // The live view.
  const canvas = h('canvas', { class: 'scene-canvas', role: 'img', tabindex: '0',
    'aria-label': `3D view of the scene of ${job.name} and the virtual user; drag to orbit, wheel to zoom, or use the buttons below`,
    'aria-describedby': 'view-caption' });
  const viewCaption = h('p', { id: 'view-caption', class: 'help', 'aria-live': 'off' }, 'Waiting for the stream…');
  // The 3D view: a WebGL context, 0.15-0.5 s to make on a software renderer (SwiftShader) while
  // the page waits. A running job's page makes it at once; a finished job's once its results
  // are drawn (what it shows then is the scene, until a run is replayed), or when it is used.
  let view = null;
  let hello = null;   // the stream's order of bones and objects, for a view made after it came
  let pageLeft = false;
  function sceneView() {
    if (!view && !pageLeft) {
      view = new SceneView(canvas, { spec, skeleton });
      if (hello) view.setOrder(hello);
      performance.mark('veritas:view-created');
    }
    return view;
  }
  onCleanup(() => { pageLeft = true; view?.dispose(); });
  if (!finishedAtLoad) sceneView();
  const viewButtons = h('div', { class: 'toolbar', role: 'group', 'aria-label': 'View controls' },
    h('button', { type: 'button', class: 'secondary', dataset: { view: 'orbit-left' }, onclick: () => sceneView()?.orbit(-0.3, 0) }, '⟲ Orbit left'),
    h('button', { type: 'button', class: 'secondary', dataset: { view: 'orbit-right' }, onclick: () => sceneView()?.orbit(0.3, 0) }, '⟳ Orbit right'),
    h('button', { type: 'button', class: 'secondary', dataset: { view: 'up' }, onclick: () => sceneView()?.orbit(0, -0.2) }, '↑ Up'),
    h('button', { type: 'button', class: 'secondary', dataset: { view: 'down' }, onclick: () => sceneView()?.orbit(0, 0.2) }, '↓ Down'),
    h('button', { type: 'button', class: 'secondary', dataset: { view: 'zoom-in' }, onclick: () => sceneView()?.zoom(0.8) }, '+ Zoom in'),
    h('button', { type: 'button', class: 'secondary', dataset: { view: 'zoom-out' }, onclick: () => sceneView()?.zoom(1.25) }, '− Zoom out'),
    h('button', { type: 'button', class: 'secondary', dataset: { view: 'reset' }, onclick: () => sceneView()?.reset() }, 'Reset view'));
  canvas.addEventListener('keydown', (e) => {
    const keys = { ArrowLeft: () => sceneView()?.orbit(-0.15, 0), ArrowRight: () => sceneView()?.orbit(0.15, 0), ArrowUp: () => sceneView()?.orbit(0, -0.1),
      ArrowDown: () => sceneView()?.orbit(0, 0.1), '+': () => sceneView()?.zoom(0.9), '=': () => sceneView()?.zoom(0.9), '-': () => sceneView()?.zoom(1.1), Home: () => sceneView()?.reset() };
    if (keys[e.key]) { e.preventDefault(); keys[e.key](); }
  });

  // Replay of a finished run from its stored motion (motion.bvh): play, pause and scrub.
  const replay = { active: false, bvh: null, frame: 0, playing: false, raf: 0, last: 0 };
  const replayRun = h('select', { id: 'replay-run' });
  const replayLoad = h('button', { type: 'button', class: 'secondary', id: 'replay-load' }, 'Load the motion');
  const replayPlay = h('button', { type: 'button', class: 'secondary', id: 'replay-play', disabled: true, 'aria-pressed': 'false' }, '▶ Play');
  const replayScrub = h('input', { type: 'range', id: 'replay-time', min: '0', max: '0', step: '1', value: '0', disabled: true, 'aria-valuetext': 't = 0 s' });
  const replayStop = h('button', { type: 'button', class: 'secondary', id: 'replay-stop', disabled: true }, 'Back to live');
  const replayText = h('p', { class: 'help', id: 'replay-status' }, 'Runs can be replayed once they have finished.');
  const replayBox = h('div', { class: 'replay', role: 'group', 'aria-labelledby': 'replay-heading' },
    h('h3', { id: 'replay-heading' }, 'Replay a finished run'),
    h('div', { class: 'toolbar' }, h('label', { for: 'replay-run' }, 'Run '), replayRun, replayLoad),
    h('div', { class: 'toolbar' }, replayPlay, h('label', { for: 'replay-time' }, 'Time'), replayScrub, replayStop),
    replayText);
  function showFrame(f) {
    replay.frame = Math.max(0, Math.min(replay.bvh.frames.length - 1, f));
    sceneView()?.pose(poseAt(replay.bvh, replay.frame));
    const t = replay.frame * replay.bvh.frameTime;
    replayScrub.value = String(replay.frame);
    replayScrub.setAttribute('aria-valuetext', `t = ${fmt(t, 3)} s`);
    viewCaption.textContent = `Replay of run ${replayRun.value}${runNames.has(Number(replayRun.value)) ? ` · ${runNames.get(Number(replayRun.value))}` : ''}, t = ${fmt(t, 3)} s of ${fmt((replay.bvh.frames.length - 1) * replay.bvh.frameTime, 3)} s`;
  }
  function setPlaying(on) {
    replay.playing = on;
    replayPlay.textContent = on ? '❚❚ Pause' : '▶ Play';
    replayPlay.setAttribute('aria-pressed', on ? 'true' : 'false');
    cancelAnimationFrame(replay.raf);
    if (!on) return;
    if (replay.frame >= replay.bvh.frames.length - 1) showFrame(0);
    replay.last = performance.now();
    let at = replay.frame * replay.bvh.frameTime;
    const tick = (now) => {
      at += (now - replay.last) / 1000;
      replay.last = now;
      const f = Math.floor(at / replay.bvh.frameTime);
      if (f !== replay.frame) showFrame(f);
      if (replay.frame >= replay.bvh.frames.length - 1) { setPlaying(false); return; }
      replay.raf = requestAnimationFrame(tick);
    };
    replay.raf = requestAnimationFrame(tick);
  }
  replayLoad.addEventListener('click', async () => {
    if (replayRun.value === '') return;
    replayText.textContent = 'Loading the motion…';
    try {
      const res = await api(`/jobs/${encodeURIComponent(id)}/runs/${replayRun.value}/motion.bvh`, { raw: true });
      replay.bvh = parseBvh(await res.text());
      replay.active = true;
      replayScrub.max = String(replay.bvh.frames.length - 1);
      for (const el of [replayPlay, replayScrub, replayStop]) el.disabled = false;
      replayText.textContent = `${replay.bvh.frames.length} frames, every ${fmt(replay.bvh.frameTime, 3)} s (the avatar only: objects stay where the scene puts them).`;
      showFrame(0);
      announce(`Motion of run ${replayRun.value} loaded.`);
    } catch (err) {
      replayText.textContent = `Could not load the motion: ${err.message}`;
    }
  });
  replayPlay.addEventListener('click', () => setPlaying(!replay.playing));
  replayScrub.addEventListener('input', () => { setPlaying(false); showFrame(Number(replayScrub.value)); });
  replayStop.addEventListener('click', () => {
    setPlaying(false);
    replay.active = false;
    for (const el of [replayPlay, replayScrub, replayStop]) el.disabled = true;
    replayText.textContent = 'Back to the live stream.';
    viewCaption.textContent = terminal(job.status) ? 'The job has finished.' : 'Waiting for the next step…';
  });
  onCleanup(() => cancelAnimationFrame(replay.raf));
  function syncReplayRuns(runs) {
    const finished = runs.filter((r) => r.status === 'finished');
    const have = new Set([...replayRun.options].map((o) => o.value));
    for (const r of finished) if (!have.has(String(r.run))) replayRun.append(h('option', { value: String(r.run) }, `Run ${r.run} · ${r.user_model}`));
    replayLoad.disabled = replayRun.options.length === 0;
  }

  // Task states per run, from the stream (it replays the stored ones to a late client).
  const tasks = new Map();   // run -> Map(path -> state)
  const runNames = new Map();
  let shownRun = null;       // null: follow the live run
  let liveRun = null;        // the run the 3D view follows (set by its steps)
  let lastTaskRun = null;    // the run of the latest task message
  // The tree shows the chosen run, else the run the view follows (if it has tasks), else the latest.
  const treeRun = () => shownRun ?? (liveRun !== null && tasks.has(liveRun) ? liveRun : lastTaskRun);
  const runSelect = h('select', { id: 'tree-run' }, h('option', { value: '' }, 'the run streaming now'));
  runSelect.addEventListener('change', () => { shownRun = runSelect.value === '' ? null : Number(runSelect.value); drawTree(); });
  const treeBox = h('div', { class: 'task-tree', id: 'task-tree', 'aria-live': 'polite', 'aria-relevant': 'all' });
  // What the user sees: the latest eye frames of the tree's run, else of the latest run with frames.
  const reps = Number.isInteger(spec?.params?.repetitions) ? spec.params.repetitions : 1;
  const userOf = (run) => {
    if (runNames.has(run)) return runNames.get(run);
    const u = spec?.user_models?.[Math.floor(run / reps)];
    return typeof u === 'string' ? u.replace(/^preset:/, '') : (u?.name ?? u?.preset ?? '');
  };
  const liveEyes = recordsFrames(spec)
    ? new LiveEyes({ userOf, eyes: spec.params.vision.eyes ?? 'both', runToShow: (withFrames, latest) => { const r = treeRun(); return r !== null && withFrames.has(r) ? r : latest; } })
    : null;
  if (liveEyes) onCleanup(() => liveEyes.dispose());
  function runLabel(run) { return `Run ${run}${runNames.has(run) ? ` · ${runNames.get(run)}` : ''}`; }
  function drawTree() {
    const run = treeRun();
    liveEyes?.update();
    treeBox.dataset.run = run === null ? '' : String(run);
    clear(treeBox).append(run === null || !tasks.has(run)
      ? h('p', { class: 'help' }, 'No task has started yet.')
      : h('div', {}, h('p', { class: 'help' }, runLabel(run)), taskTree(tasks.get(run))));
  }
  function syncRunOptions() {
    const have = new Set([...runSelect.options].map((o) => o.value));
    for (const run of [...new Set([...tasks.keys(), ...runNames.keys()])].sort((a, b) => a - b)) {
      if (!have.has(String(run))) runSelect.append(h('option', { value: String(run) }, runLabel(run)));
    }
  }

  const results = h('section', { 'aria-labelledby': 'results-heading', id: 'results' });
  const downloads = h('p', { class: 'toolbar' });

  root.append(
    h('h1', {}, job.name),
    h('div', { class: 'card job-head' },
      h('p', {}, 'Status: ', badge, ' ', runsText),
      bar,
      h('p', { class: 'toolbar' }, cancelButton, deleteButton,
        h('a', { class: 'button secondary', href: `#/submit?from=${encodeURIComponent(id)}` }, 'New job from this one')),
      errorText),
    h('section', { class: 'card live', 'aria-labelledby': 'live-heading' },
      h('h2', { id: 'live-heading' }, 'Live view'),
      h('div', { class: 'live-grid' },
        h('div', { class: 'view' }, canvas, viewCaption, viewButtons, replayBox),
        h('div', { class: 'tree' },
          h('section', { class: 'eyes', 'aria-labelledby': 'eyes-heading' },
            h('h3', { id: 'eyes-heading' }, 'What the user sees'),
            liveEyes ? liveEyes.element : noFramesNote()),
          h('h3', {}, 'Task tree'),
          h('label', { for: 'tree-run' }, 'Show the tasks of '), runSelect, treeBox))),
    results);

  function showJob() {
    badge.replaceChildren(statusBadge(job.status));
    updateProgress(bar, job.progress.fraction);
    runsText.textContent = `${job.progress.runs_done} of ${job.progress.runs_total} runs done`;
    cancelButton.hidden = terminal(job.status);
    deleteButton.hidden = job.status === 'running';
    if (job.error) errorText.textContent = `Error: ${job.error}`;
  }
  showJob();

  let resultsShown = false;
  // A job streaming many short runs sends a run_finished every few milliseconds: one request at a time.
  const refresh = coalesced(async () => {
    const before = job.status;
    job = await api(`/jobs/${encodeURIComponent(id)}`);
    showJob();
    if (before !== job.status) announce(`Job ${job.status}: ${job.progress.runs_done} of ${job.progress.runs_total} runs done.`);
    if (terminal(job.status) && !resultsShown) { resultsShown = true; await showResults(); }
  });

  // Step messages, drawn once per animation frame: the followed run's latest.
  const pendingSteps = new Map();  // run -> its latest step (raw text or parsed)
  const finishedRuns = new Set();
  let stepFrame = 0;
  let received = 0;
  function queueStep(run, message) {
    pendingSteps.set(run, message);
    received += 1;
    canvas.dataset.received = String(received);
    if (!stepFrame) stepFrame = requestAnimationFrame(drawStep);
  }
  function drawStep() {
    stepFrame = 0;
    // Follow a run until it has finished and shown its last step, then the next one streaming.
    if (liveRun === null || (finishedRuns.has(liveRun) && !pendingSteps.has(liveRun))) {
      const open = [...pendingSteps.keys()].filter((r) => !finishedRuns.has(r));
      const candidates = open.length ? open : [...pendingSteps.keys()];
      if (candidates.length) { liveRun = Math.min(...candidates); if (shownRun === null) drawTree(); }
    }
    const raw = pendingSteps.get(liveRun);
    pendingSteps.clear();
    if (raw === undefined || replay.active) return;
    const m = typeof raw === 'string' ? JSON.parse(raw) : raw;
    sceneView()?.step(m);
    captionFor(m);
  }
  onCleanup(() => cancelAnimationFrame(stepFrame));
  // The caption names the step shown, rewritten at most 4 times a second: each rewrite is a
  // layout and a raster of its line, which a software renderer pays for in the frame it lands in.
  let captionStep = null;
  let captionTimer = 0;
  let captionAt = 0;
  const stepCaption = () => `${runLabel(captionStep.run)}, t = ${fmt(captionStep.t, 3)} s (step ${captionStep.step})${resultsShown ? ' — the job has finished' : ''}`;
  function captionFor(m) {
    captionStep = m;
    if (captionTimer) return;
    captionTimer = setTimeout(() => {
      captionTimer = 0;
      captionAt = performance.now();
      if (!replay.active) viewCaption.textContent = stepCaption();
    }, Math.max(0, captionAt + 250 - performance.now()));
  }
  onCleanup(() => clearTimeout(captionTimer));
  // A screen shows ~60 frames a second; a level-2 run can stream thousands of steps a second,
  // whose decoding alone would leave no time to draw. Ask the server for fewer (the stream's
  // subscribe message) when more than 90 arrive a second, and for more when fewer than 40 do,
  // aiming at one step per displayed frame (60): the view draws only when a step arrives, so
  // fewer steps than frames would make the motion jerkier than the screen can show.
  const jobEveryNSteps = spec?.params?.stream?.every_n_steps ?? 20;
  let everyNSteps = jobEveryNSteps;
  let countedAt = 0;
  const rateTimer = setInterval(() => {
    const perSecond = received - countedAt;
    countedAt = received;
    if (ws?.readyState !== WebSocket.OPEN || perSecond === 0) return;
    let n = everyNSteps;
    if (perSecond > 90) n = Math.ceil((everyNSteps * perSecond) / 60);
    else if (perSecond < 40 && everyNSteps > jobEveryNSteps) n = Math.max(jobEveryNSteps, Math.floor((everyNSteps * perSecond) / 60));
    if (n !== everyNSteps) {
      everyNSteps = n;
      ws.send(JSON.stringify({ type: 'subscribe', every_n_steps: everyNSteps }));
    }
  }, 1000);
  onCleanup(() => clearInterval(rateTimer));

  // Task messages come in bursts (a finished job's stream replays hundreds at once): the run
  // picker and the tree are redrawn once per animation frame.
  let treeFrame = 0;
  let treeDue = false;
  function scheduleTree(treeChanged) {
    treeDue ||= treeChanged;
    if (treeFrame) return;
    treeFrame = requestAnimationFrame(() => {
      treeFrame = 0;
      syncRunOptions();
      if (treeDue) drawTree();
      treeDue = false;
    });
  }
  onCleanup(() => cancelAnimationFrame(treeFrame));

  // The stream.
  let ws = null;
  let closed = false;
  function connect() {
    ws = new WebSocket(streamUrl(id));
    ws.addEventListener('message', (ev) => {
      // Steps can come far faster than a screen shows them (a worker streams at simulation speed):
      // each run's latest step waits, unparsed, for the next animation frame; the others are
      // dropped, as the server drops them for a slow client.
      if (typeof ev.data === 'string' && ev.data.startsWith('{"type":"step"')) {
        const run = Number(/"run":(\d+)/.exec(ev.data.slice(0, 48))?.[1]);
        queueStep(run, ev.data);
        return;
      }
      let m;
      try { m = JSON.parse(ev.data); } catch { return; }
      if (m.type === 'hello') { hello = m; view?.setOrder(m); }
      else if (m.type === 'step') queueStep(m.run, m);
      else if (m.type === 'frame') liveEyes?.add(m);
      else if (m.type === 'task') {
        if (!tasks.has(m.run)) tasks.set(m.run, new Map());
        tasks.get(m.run).set(m.task, { state: m.state, t: m.t, message: m.message });
        lastTaskRun = m.run;
        scheduleTree(treeRun() === m.run);
      } else if (m.type === 'run_finished') {
        finishedRuns.add(m.run);
        // A finished job's stream replays its stored run events at once: they are history, not
        // news (no announcement each, no request each; the results below list the runs).
        if (finishedAtLoad) return;
        loadRunNames().catch(() => {});
        announce(`${runLabel(m.run)} finished: ${m.outcome}${m.failure ? ` (${m.failure.reason ?? ''})` : ''}.`);
        refresh().catch(() => {});
      } else if (m.type === 'job_finished') {
        closed = true;
        refresh().catch(() => {});
      }
    });
    ws.addEventListener('close', () => { if (!closed && !terminal(job.status)) setTimeout(() => { if (!closed) connect(); }, 2000); });
  }
  connect();
  const timer = setInterval(() => { if (!terminal(job.status)) refresh().catch(() => {}); }, 1500);
  onCleanup(() => { closed = true; clearInterval(timer); ws?.close(); });

  function applyRuns(runs) {
    for (const r of runs) runNames.set(r.run, r.user_model);
    syncReplayRuns(runs);
    syncRunOptions();
    for (const o of runSelect.options) if (o.value !== '') o.textContent = runLabel(Number(o.value));
    return runs;
  }
  const loadRunNames = coalesced(async () => applyRuns(await api(`/jobs/${encodeURIComponent(id)}/runs`)));
  if (!early) loadRunNames().catch(() => {});  // else they came with the results
  drawTree();

  async function showResults() {
    clear(results).append(h('h2', { id: 'results-heading' }, 'Results'));
    if (job.status !== 'succeeded') {
      results.append(h('p', {}, `The job ${job.status}${job.error ? `: ${job.error}` : ''}; it has no results summary.`));
      return;
    }
    let summary;
    let runs;
    if (early) { [summary, runs] = await early; early = null; applyRuns(runs); }
    else [summary, runs] = await Promise.all([api(`/jobs/${encodeURIComponent(id)}/results`), loadRunNames()]);
    performance.mark('veritas:results-fetched');
    viewCaption.textContent = captionStep ? stepCaption() : 'The job has finished; its motion streams live only while it runs.';
    const csv = h('a', { href: `/api/v1/jobs/${id}/results.csv`, class: 'button secondary', onclick: (e) => { e.preventDefault(); download(`/jobs/${id}/results.csv`, `${job.name}-results.csv`); } }, 'Download the results (CSV)');
    downloads.replaceChildren(csv);
    const users = summary.user_models ?? [];
    results.append(h('div', {},
      h('p', { class: 'help' }, `Level ${summary.level}, time step ${summary.time_step_s} s.`),
      downloads,
      h('table', { class: 'data', id: 'user-summary' },
        h('caption', {}, 'Per user model: success and durations (mean ± sd over the repetitions)'),
        h('thead', {}, h('tr', {}, ['User model', 'Runs', 'Success rate', 'Duration (s)', 'Failures'].map((c) => h('th', { scope: 'col' }, c)))),
        h('tbody', {}, users.map((u) => h('tr', { dataset: { user: u.name } },
          h('th', { scope: 'row' }, u.name),
          h('td', {}, String(u.runs)),
          h('td', { dataset: { value: u.success_rate } }, pct(u.success_rate)),
          h('td', { dataset: { mean: u.duration_s?.mean ?? '', sd: u.duration_s?.sd ?? '' } }, `${fmt(u.duration_s?.mean)} ± ${fmt(u.duration_s?.sd)}`),
          h('td', {}, (u.failures ?? []).length ? (u.failures ?? []).map((f) => h('div', {}, `${f.task}: ${f.reason}${f.distance_m !== undefined && f.distance_m !== null ? ` (${fmt(f.distance_m, 3)} m short)` : ''}`)) : 'none'))))),
      summary.exclusion ? exclusionSection(summary.exclusion) : null,
      h('h3', {}, 'Tasks'),
      pagedTable(h('table', { class: 'data', id: 'task-summary' },
        h('caption', {}, 'Per user model and task: success rate and duration (mean ± sd)'),
        h('thead', {}, h('tr', {}, ['User model', 'Task', 'Success rate', 'Duration (s)'].map((c) => h('th', { scope: 'col' }, c))))),
      users.flatMap((u) => (u.tasks ?? []).map((t) => ({ u, t }))), ({ u, t }) => h('tr', {},
        h('th', { scope: 'row' }, u.name), h('td', {}, t.path), h('td', {}, pct(t.success_rate)),
        h('td', {}, `${fmt(t.duration_s?.mean)} ± ${fmt(t.duration_s?.sd)}`)), { noun: 'task rows', id: 'task-summary' }),
      h('h3', {}, 'Effort and comfort at six body locations'),
      summary.level === 0 ? h('p', {}, 'Level 0 checks postures only: it has no body-location metrics.') : null,
      summary.level === 0 ? null : METRICS.map((m) => metricFigure(m, users.map((u) => ({ name: u.name, values: u.body_locations })),
        { id: `table-${m.key}`, caption: `${m.label} by body location and user model` })),
      timeSeries(runs),
      gallery(runs),
      h('h3', {}, 'Runs'),
      pagedTable(h('table', { class: 'data', id: 'runs' },
        h('caption', {}, 'Every run, with its outcome and failure'),
        h('thead', {}, h('tr', {}, ['Run', 'User model', 'Repetition', 'Outcome', 'Duration (s)', 'Failure', 'Motion'].map((c) => h('th', { scope: 'col' }, c))))),
      runs, (r) => h('tr', {},
        h('th', { scope: 'row' }, String(r.run)), h('td', {}, r.user_model), h('td', {}, String(r.repetition)),
        h('td', {}, r.outcome ?? r.status), h('td', {}, fmt(r.duration_s)),
        h('td', {}, r.failure ? `${r.failure.task ?? ''} ${r.failure.reason ?? ''}${r.failure.distance_m !== undefined && r.failure.distance_m !== null ? ` (${fmt(r.failure.distance_m, 3)} m)` : ''}${r.failure.joint ? `, ${r.failure.joint}` : ''}` : '—'),
        h('td', {}, motionLink(r.run, 'motion.bvh', 'bvh', `BVH of run ${r.run}`), ' · ',
          motionLink(r.run, 'scene.glb', 'glb', `glTF scene of run ${r.run}`))), { noun: 'runs', id: 'runs' })));
    performance.mark('veritas:results-in-page');
    announce('Results loaded.');
  }

  // A run's motion as a download: BVH (the avatar) or glTF (the scene, the avatar and the motion).
  function motionLink(run, file, extension, label) {
    return h('a', { href: `/api/v1/jobs/${id}/runs/${run}/${file}`, onclick: (e) => { e.preventDefault(); download(`/jobs/${id}/runs/${run}/${file}`, `${job.name}-run${run}.${extension}`); } }, label);
  }

  // The frames gallery of a chosen run (loaded when asked for), or why there is none.
  function gallery(runs) {
    if (!recordsFrames(spec)) {
      return h('section', { 'aria-labelledby': 'frames-heading', id: 'frames' },
        h('h3', { id: 'frames-heading' }, 'What the user saw'), noFramesNote());
    }
    const g = framesGallery({ jobId: id, runs, userOf });
    onCleanup(() => g.dispose());
    return g.element;
  }

  // A chosen joint's angle and torque over a chosen run (GET .../runs/{run}/timeseries).
  function timeSeries(runs) {
    const runChoice = h('select', { id: 'ts-run' }, runs.map((r) => h('option', { value: String(r.run) }, `Run ${r.run} · ${r.user_model}`)));
    const jointChoice = h('select', { id: 'ts-joint' }, (skeleton.joints ?? []).map((j) => h('option', { value: j.name }, j.name)));
    const arm = spec?.scenario?.reference_arm === 'left' ? 'Left' : 'Right';
    jointChoice.value = `${arm}Elbow_joint`;
    const out = h('div', { id: 'ts-out', 'aria-live': 'polite' });
    async function show() {
      clear(out).append(h('p', { class: 'help' }, 'Loading…'));
      try {
        const joint = jointChoice.value;
        const ts = await api(`/jobs/${encodeURIComponent(id)}/runs/${runChoice.value}/timeseries?joints=${encodeURIComponent(joint)}&fields=angle,torque`);
        const s = ts.series?.[joint] ?? {};
        const dofs = Math.max(0, ...(s.angle ?? []).map((a) => (a ? a.length : 0)));
        clear(out).append(
          seriesFigure({ title: `${joint} angle, run ${runChoice.value}`, unit: '°', t: ts.t, id: 'ts-angle',
            lines: Array.from({ length: dofs }, (_, d) => ({ name: `DoF ${d + 1}`, values: (s.angle ?? []).map((a) => a?.[d] ?? null) })) }),
          seriesFigure({ title: `${joint} torque, run ${runChoice.value}`, unit: 'N·m', t: ts.t, id: 'ts-torque',
            lines: [{ name: 'torque magnitude', values: s.torque ?? [] }] }));
      } catch (err) {
        clear(out).append(h('p', { class: 'field-error', role: 'alert' }, `Could not load the time series: ${err.message}`));
      }
    }
    return h('section', { 'aria-labelledby': 'ts-heading' },
      h('h3', { id: 'ts-heading' }, 'A joint over time'),
      h('form', { class: 'row', onsubmit: (e) => { e.preventDefault(); show(); } },
        h('div', { class: 'field' }, h('label', { for: 'ts-run' }, 'Run'), runChoice),
        h('div', { class: 'field' }, h('label', { for: 'ts-joint' }, 'Joint'), jointChoice),
        h('div', { class: 'field' }, h('span', { class: 'label-gap', 'aria-hidden': 'true' }, ' '), h('button', { type: 'submit' }, 'Show angle and torque'))),
      out);
  }

  if (terminal(job.status)) {
    resultsShown = true;
    try { await showResults(); } finally {
      // After the frame that draws the charts (they are made in the next animation frame) and
      // the one after it, so that its context is not made while that frame is drawn.
      requestAnimationFrame(() => requestAnimationFrame(() => setTimeout(sceneView, 0)));
    }
  }
}
