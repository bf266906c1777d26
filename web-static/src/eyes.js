// What the virtual user saw: each eye's filtered view, stored as PNG by a job whose params have
// `vision` (docs/senses.md, "Frames"). The frames need the bearer key, which an <img src> cannot
// send: their bytes are fetched with api() and shown through object URLs, each revoked when its
// image is replaced or the page is left.
import { api } from './api.js';
import { clear, fmt, h } from './dom.js';

/// "2.0 s", "0.25 s": the frame's simulated time as a reader expects it (at least one decimal).
export function seconds(t) {
  const s = fmt(t, 4);
  return /^-?\d+$/.test(s) ? `${s}.0` : s;
}

const EYE = { left: 'Left', right: 'Right' };

/// The caption and alt text of a frame: "Left eye of elderly at 2.0 s, through the user's vision".
export function frameCaption(frame, user) {
  const who = user ? `of ${user}` : 'of the user';
  const how = frame.filtered === false ? 'unfiltered' : 'through the user\'s vision';
  return `${EYE[frame.eye] ?? frame.eye} eye ${who} at ${seconds(frame.t)} s, ${how}`;
}

/// Whether a job spec asks for eye frames (params.vision with frames_every_s > 0, 1 by default).
export function recordsFrames(spec) {
  const v = spec?.params?.vision;
  return !!v && typeof v === 'object' && (v.frames_every_s ?? 1) > 0;
}

/// The note of a job that records no eye frames, and how to ask for them.
export function noFramesNote() {
  return h('p', { class: 'help no-frames' },
    'This job records no eye frames. To see through the user\'s eyes, submit a job with ',
    h('code', {}, '"vision": {"frames_every_s": 1}'), ' in its ', h('code', {}, 'params'),
    ' (on the Submit page: "Record what the user sees").');
}

/// Object URLs of fetched frames, by frame id; revoke() frees them all (a page's teardown).
export class FrameUrls {
  constructor() { this.urls = new Map(); }
  async get(frameId) {
    if (this.urls.has(frameId)) return this.urls.get(frameId);
    const res = await api(`/frames/${encodeURIComponent(frameId)}`, { raw: true });
    const url = URL.createObjectURL(await res.blob());
    if (this.urls.has(frameId)) { URL.revokeObjectURL(url); return this.urls.get(frameId); }
    this.urls.set(frameId, url);
    return url;
  }
  drop(frameId) {
    const url = this.urls.get(frameId);
    if (url) URL.revokeObjectURL(url);
    this.urls.delete(frameId);
  }
  revoke() { for (const id of [...this.urls.keys()]) this.drop(id); }
}

/// The live panel: the latest left and right frames of one run, as `frame` messages arrive.
/// userOf(run) names the run's user model; runToShow(runsWithFrames) picks the run (the task
/// tree's if it has frames, else the latest with frames); eyes: the job's params.vision.eyes.
export class LiveEyes {
  constructor({ userOf, runToShow, eyes = 'both' }) {
    this.userOf = userOf;
    this.runToShow = runToShow;
    this.frames = new Map();   // run -> {left, right}: the latest frame message of each eye
    this.lastRun = null;       // the run of the latest frame message
    this.urls = new FrameUrls();
    this.eyes = {};
    const figure = (eye) => {
      const img = h('img', { class: 'eye-frame', dataset: { eye }, alt: '', hidden: true });
      const caption = h('figcaption', { class: 'help' }, `${EYE[eye]} eye: no frame yet.`);
      this.eyes[eye] = { img, caption, want: null, shown: null, loading: false };
      return h('figure', { class: 'eye', dataset: { eye } }, img, caption);
    };
    this.status = h('p', { class: 'help', id: 'eyes-status' }, 'Waiting for the first eye frames…');
    this.element = h('div', { class: 'eyes-live', id: 'eyes-live', dataset: { run: '' } },
      h('div', { class: 'eye-pair' }, ['left', 'right'].filter((e) => eyes === 'both' || eyes === e).map(figure)), this.status);
  }

  /// A `{"type":"frame","run","frame_id","t","eye","url"}` message.
  add(m) {
    if (!this.frames.has(m.run)) this.frames.set(m.run, {});
    const latest = this.frames.get(m.run);
    if (!latest[m.eye] || latest[m.eye].t <= m.t) latest[m.eye] = { id: m.frame_id, t: m.t, eye: m.eye };
    this.lastRun = m.run;
    this.update();
  }

  /// Shows the chosen run's latest frames (called too when the task tree's run changes).
  update() {
    if (!this.frames.size) return;
    const wanted = this.runToShow(new Set(this.frames.keys()), this.lastRun);
    const run = this.frames.has(wanted) ? wanted : this.lastRun;
    this.element.dataset.run = String(run);
    const latest = this.frames.get(run);
    for (const eye of Object.keys(this.eyes)) {
      const e = this.eyes[eye];
      e.want = latest[eye] ? { ...latest[eye], run } : null;
      this.load(eye);
    }
    const t = Math.max(...Object.values(latest).map((f) => f.t));
    this.status.textContent = `Run ${run}${this.userOf(run) ? ` · ${this.userOf(run)}` : ''}: the latest frames, at ${seconds(t)} s of simulated time.`;
  }

  // One fetch per eye at a time; a frame that arrived meanwhile is fetched next, the ones in
  // between are skipped (as the 3D view skips steps).
  async load(eye) {
    const e = this.eyes[eye];
    if (e.loading || !e.want || e.want.id === e.shown?.id) return;
    e.loading = true;
    const frame = e.want;
    try {
      const url = await this.urls.get(frame.id);
      // Decoded before it replaces the shown frame, so that the panel never flashes empty.
      const next = new Image();
      next.src = url;
      await next.decode();
      if (this.disposed) return;
      const previous = e.shown;
      e.img.src = url;
      e.img.dataset.frame = frame.id;
      e.img.dataset.t = String(frame.t);
      const text = frameCaption(frame, this.userOf(frame.run));
      e.img.alt = text;
      e.img.hidden = false;
      e.caption.textContent = text;
      e.shown = frame;
      if (previous && previous.id !== frame.id) this.urls.drop(previous.id);
    } catch (err) {
      e.caption.textContent = `${EYE[eye]} eye: could not load the frame (${err.message}).`;
      e.want = null;
    } finally {
      e.loading = false;
    }
    if (!this.disposed) this.load(eye);
  }

  dispose() { this.disposed = true; this.urls.revoke(); }
}

const PAGE = 40;   // thumbnails shown at once; "Show more" adds as many again

/// The frames gallery of a finished job: a run picker; the chosen run's frames (GET
/// .../runs/{run}/frames) in time order, left and right side by side per time, 40 at a time;
/// a thumbnail opens larger in a dialog. Returns {element, dispose}.
export function framesGallery({ jobId, runs, userOf }) {
  const urls = new FrameUrls();
  const runChoice = h('select', { id: 'frames-run' }, runs.map((r) => h('option', { value: String(r.run) }, `Run ${r.run} · ${r.user_model}`)));
  // Not a live region (40 images read out at once): the count says what was shown.
  const out = h('div', { id: 'frames-out' });
  const bigImage = h('img', { class: 'eye-frame large', alt: '' });
  const bigCaption = h('p', { id: 'frame-dialog-caption' });
  const dialog = h('dialog', { class: 'frame-dialog', id: 'frame-dialog', 'aria-labelledby': 'frame-dialog-caption' },
    bigCaption, bigImage,
    h('p', {}, h('button', { type: 'button', class: 'secondary', onclick: () => dialog.close() }, 'Close')));
  let opener = null;
  dialog.addEventListener('close', () => { opener?.focus(); opener = null; });
  let generation = 0;

  function open(button, img) {
    bigImage.src = img.src;
    bigImage.alt = img.alt;
    bigImage.width = Number(img.dataset.width);
    bigImage.height = Number(img.dataset.height);
    bigCaption.textContent = img.alt;
    opener = button;
    dialog.showModal();
  }

  function thumbnail(frame, user, queue) {
    const text = frameCaption(frame, user);
    const img = h('img', { class: 'eye-frame', alt: text, width: String(frame.width), height: String(frame.height),
      dataset: { frame: frame.id, eye: frame.eye, t: String(frame.t), width: String(frame.width), height: String(frame.height) } });
    const button = h('button', { type: 'button', class: 'frame-thumb', 'aria-describedby': 'frames-open-help', onclick: () => { if (img.src) open(button, img); } }, img);
    queue.push(async (gen) => {
      const url = await urls.get(frame.id);
      if (gen === generation) img.src = url;
    });
    return h('figure', { class: 'eye', dataset: { eye: frame.eye } }, button, h('figcaption', { class: 'help' }, text));
  }

  // At most 4 fetches at once, in the order the thumbnails appear.
  async function fetchAll(queue, gen) {
    const next = async () => {
      while (queue.length && gen === generation) {
        const job = queue.shift();
        try { await job(gen); } catch { /* the caption stays; the image shows its alt text */ }
      }
    };
    await Promise.all([next(), next(), next(), next()]);
  }

  async function show() {
    generation += 1;
    const gen = generation;
    urls.revoke();
    const run = Number(runChoice.value);
    clear(out).append(h('p', { class: 'help' }, 'Loading…'));
    let frames;
    try {
      frames = await api(`/jobs/${encodeURIComponent(jobId)}/runs/${run}/frames`);
    } catch (err) {
      clear(out).append(h('p', { class: 'field-error', role: 'alert' }, `Could not load the frames: ${err.message}`));
      return;
    }
    if (gen !== generation) return;
    // Per time, left before right (a run that rendered one eye has one per time).
    const byTime = new Map();
    for (const f of frames) {
      if (!byTime.has(f.t)) byTime.set(f.t, []);
      byTime.get(f.t).push(f);
    }
    const times = [...byTime.keys()].sort((a, b) => a - b);
    for (const t of times) byTime.get(t).sort((a, b) => (a.eye === b.eye ? 0 : a.eye === 'left' ? -1 : 1));
    const user = userOf(run);
    const list = h('ol', { class: 'frames-list', id: 'frames-list', dataset: { run: String(run), count: String(frames.length) } });
    const more = h('button', { type: 'button', class: 'secondary', id: 'frames-more' });
    let shown = 0;
    let shownFrames = 0;
    function addPage() {
      const queue = [];
      const limit = shownFrames + PAGE;
      while (shown < times.length && shownFrames < limit) {
        const t = times[shown];
        list.append(h('li', { class: 'frame-time', dataset: { t: String(t) } },
          h('span', { class: 'frame-time-label' }, `${seconds(t)} s`),
          h('div', { class: 'eye-pair' }, byTime.get(t).map((f) => thumbnail(f, user, queue)))));
        shown += 1;
        shownFrames += byTime.get(t).length;
      }
      const left = frames.length - shownFrames;
      more.hidden = left <= 0;
      more.textContent = `Show more (${left} more frame${left === 1 ? '' : 's'})`;
      fetchAll(queue, gen);
    }
    const count = h('p', { class: 'help', id: 'frames-count', role: 'status' });
    function announceCount() { count.textContent = `Run ${run}${user ? ` · ${user}` : ''}: ${frames.length} frame${frames.length === 1 ? '' : 's'} at ${times.length} time${times.length === 1 ? '' : 's'}; ${shownFrames} shown.`; }
    more.addEventListener('click', () => {
      const first = list.children.length;
      addPage();
      announceCount();
      list.children[first]?.querySelector('button')?.focus();  // the button may have gone
    });
    if (!frames.length) {
      clear(out).append(h('p', { class: 'help' }, `Run ${run} stored no eye frames.`));
      return;
    }
    addPage();
    announceCount();
    clear(out).append(count, list, more);
  }

  const element = h('section', { 'aria-labelledby': 'frames-heading', id: 'frames' },
    h('h3', { id: 'frames-heading' }, 'What the user saw'),
    h('p', { class: 'help', id: 'frames-open-help' }, 'Each eye\'s view through the user\'s vision; select a frame (click or Enter) to open it larger.'),
    h('form', { class: 'row', onsubmit: (e) => { e.preventDefault(); show(); } },
      h('div', { class: 'field' }, h('label', { for: 'frames-run' }, 'Run'), runChoice),
      h('div', { class: 'field' }, h('span', { class: 'label-gap', 'aria-hidden': 'true' }, ' '), h('button', { type: 'submit', id: 'frames-show' }, 'Show the frames'))),
    out, dialog);
  return { element, dispose: () => { generation += 1; urls.revoke(); } };
}
