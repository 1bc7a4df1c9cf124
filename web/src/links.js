// SPDX-License-Identifier: Apache-2.0
// Links: each link and its virtual channels, with every counter, its state, the time
// of its last data and its rates over the last hour or day (the daemon keeps a day,
// in memory); renewed every 5 s while the page is open.

import { api, noLinks } from './api.js';
import { el } from './format.js';
import { plot } from './plot.js';

const SPANS = { hour: 3600, day: 86400 };

// The link's rates since `from`: what arrives, and what was lost or bad.
async function ratePlots(name, from) {
  const box = el('div', { class: 'plots', 'data-rates': name });
  const r = await api(`/api/v1/links/${encodeURIComponent(name)}/rates?from=${Math.floor(from)}`);
  if (r.time_unix.length < 1) {
    box.append(el('p', { class: 'muted' }, 'No rates yet: the daemon keeps one every 10 s.'));
    return box;
  }
  // Each rate holds over its interval: steps from each interval's start, the last
  // carried to its end.
  const x = [...r.start_unix, r.time_unix.at(-1)];
  const held = (v) => [...v, v.at(-1)];
  plot(box, { title: `${name}: CADUs and samples`, yLabel: 'per second', x, steps: true,
              ys: [{ label: 'CADUs/s', values: held(r.cadus_per_s) }, { label: 'samples/s', values: held(r.samples_per_s) }] });
  plot(box, { title: `${name}: frame errors and missing packets`, yLabel: 'per second', x, steps: true,
              ys: [{ label: 'frame errors/s', values: held(r.frame_errors_per_s) },
                   { label: 'packets missing/s', values: held(r.packets_missing_per_s) }] });
  return box;
}

const label = (k) => k.replaceAll('_', ' ');

function kvTable(entries) {
  return el('table', { class: 'plain kv' }, el('tbody', {}, entries.map(([k, v]) =>
    el('tr', {}, el('th', {}, label(k)), el('td', { class: 'num' }, v)))));
}

// The link's own counters, then each breakdown: by virtual channel (a row each, a
// column per counter), by APID.
function counterTable(counters) {
  const entries = Object.entries(counters ?? {});
  const out = [kvTable(entries.filter(([, v]) => typeof v !== 'object'))];
  for (const [name, v] of entries.filter(([, x]) => x && typeof x === 'object')) {
    const rows = Object.entries(v);
    if (!rows.length) continue;
    out.push(el('h3', {}, name === 'vc' ? 'by virtual channel' : label(name)));
    if (rows.every(([, x]) => typeof x !== 'object')) {
      out.push(kvTable(rows));
      continue;
    }
    const keys = [...new Set(rows.flatMap(([, x]) => Object.keys(x)))];
    out.push(el('table', { class: 'plain' },
      el('thead', {}, el('tr', {}, el('th', {}, name === 'vc' ? 'VC' : ''), keys.map((k) => el('th', {}, label(k))))),
      el('tbody', {}, rows.map(([id, x]) => el('tr', {}, el('td', {}, id),
        keys.map((k) => el('td', { class: 'num' }, typeof x[k] === 'object' ? JSON.stringify(x[k]) : (x[k] ?? '—'))))))));
  }
  return out;
}

export async function linksPage(main) {
  const box = el('div', { id: 'links' });
  const span = el('select', { id: 'rates-span' },
    el('option', { value: 'hour' }, 'last hour'), el('option', { value: 'day' }, 'last day'));
  const render = async () => {
    const { links } = await api('/api/v1/links');
    const from = Date.now() / 1000 - SPANS[span.value];
    const sections = [];
    for (const l of links) {
      sections.push(el('section', { class: 'link', 'data-link': l.name },
        el('h2', {}, l.name, ' ', el('span', { class: `state-${l.state}` }, l.state)),
        el('p', {}, `last data ${l.last_data_time ?? '—'} (UTC)`, l.last_error ? ` · last error: ${l.last_error}` : '',
          l.accept_errors ? ` · accept errors: ${l.accept_errors}` : ''),
        await ratePlots(l.name, from),
        ...counterTable(l.counters)));
    }
    box.replaceChildren(...(sections.length ? sections : [el('p', { class: 'muted' }, noLinks())]));
  };
  span.addEventListener('change', () => render().catch(() => {}));
  main.replaceChildren(el('h1', {}, 'Links'), el('p', { class: 'controls' }, el('label', {}, 'Rates over the ', span)), box);
  await render();
  const timer = setInterval(() => render().catch(() => {}), 5000);
  addEventListener('pagehide', () => clearInterval(timer), { once: true });
}
