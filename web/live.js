// The page's live mode (docs/live.md): served by `scripts/web.sh serve --follow DIR`, it hears of
// each volume as the scanner completes it (live/stream, server-sent events), fetches it and hands
// it to the engine's worker, which realigns it, updates the model and answers with the run so
// far; the page draws the model's map again. Uses app.js's page, state, request and controls.
'use strict';

// Whether the server follows a live run: its live/info, or null.
async function liveInfo() {
  try {
    const response = await fetch('live/info');
    return response.ok ? await response.json() : null;
  } catch {
    return null;
  }
}

async function fetchBytes(url) {
  const response = await fetch(url);
  if (!response.ok) throw new Error(`${url}: HTTP ${response.status}`);
  return response.arrayBuffer();
}

function showLive(m) {
  const live = m.live || {};
  const flagged = live.flagged ? `, ${live.flagged} flagged` : '';
  const last = live.last ? ` · last FD ${live.last.fd.toFixed(2)} mm` : '';
  $('live').hidden = false;
  $('live').textContent = `LIVE · ${live.volumes || 0} volumes${flagged}${last}`;
  $('files').textContent = m.model || 'the model waits for the task\'s first block';
  for (const w of live.warnings || []) showBanner(w, 'warning');
  Object.assign(window.boldray.live, {volumes: live.volumes || 0, flagged: live.flagged || 0,
    model: m.model || '', timePoints: m.timePoints});
}

async function followLive(info) {
  if (!info.anat || !info.events)
    throw new Error(`the followed folder ${info.folder} needs anat.nii.gz and events.tsv beside the volumes`);
  window.boldray.live = {volumes: 0, flagged: 0, model: '', timePoints: 0};
  $('default-data').hidden = true;
  showProgress(0, 'Downloading the anatomy');
  const [anat, events] = await Promise.all([fetchBytes('live/files/' + info.anat),
    fetchBytes('live/files/' + info.events)]);
  showProgress(1, 'Preparing the study…');
  page.study = await request({type: 'follow', anat: {name: info.anat, bytes: anat},
    events: {name: info.events, bytes: events}, words: [...page.loadWords]}, [anat, events]);
  showProgress(null);
  window.boldray.loaded = true;
  $('live').hidden = false;
  $('live').textContent = 'LIVE · waiting for the first volume';
  // The volumes in order, one at a time: each is fetched, taken in, then drawn.
  const queue = [];
  let busy = false;
  const next = async () => {
    if (busy || !queue.length) return;
    busy = true;
    try {
      const name = queue.shift();
      const bytes = await fetchBytes('live/files/' + encodeURIComponent(name));
      const m = await request({type: 'volume', name, bytes}, [bytes]);
      const first = !page.study.hasFunctional && m.hasFunctional;
      Object.assign(page.study, {timePoints: m.timePoints, tr: m.tr, hasFunctional: m.hasFunctional,
        model: m.model});
      window.boldray.timePoints = m.timePoints;
      if (first && !state.mode) state.mode = 'combined';
      if (m.hasFunctional) state.time = MODEL_MAP;  // the model's map, growing in confidence
      showLive(m);
      syncControls();
      requestRender();
    } catch (e) {
      showBanner(e.message);
      window.boldray.error = e.message;
    } finally {
      busy = false;
      next();
    }
  };
  const stream = new EventSource('live/stream');
  stream.onmessage = (event) => {
    queue.push(...JSON.parse(event.data).names);
    next();
  };
  requestRender();
}
