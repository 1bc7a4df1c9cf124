// Links: each link and its virtual channels, with every counter, its state and the
// time of its last data; renewed every 5 s while the page is open.

import { api } from './api.js';
import { el } from './format.js';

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
  const render = async () => {
    const { links } = await api('/api/v1/links');
    box.replaceChildren(...(links.length ? links.map((l) => el('section', { class: 'link', 'data-link': l.name },
      el('h2', {}, l.name, ' ', el('span', { class: `state-${l.state}` }, l.state)),
      el('p', {}, `last data ${l.last_data_time ?? '—'} (UTC)`, l.last_error ? ` · last error: ${l.last_error}` : '',
        l.accept_errors ? ` · accept errors: ${l.accept_errors}` : ''),
      ...counterTable(l.counters))) : [el('p', { class: 'muted' }, 'No link is configured.')]));
  };
  main.replaceChildren(el('h1', {}, 'Links'), box);
  await render();
  const timer = setInterval(() => render().catch(() => {}), 5000);
  addEventListener('pagehide', () => clearInterval(timer), { once: true });
}
