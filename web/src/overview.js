// SPDX-License-Identifier: Apache-2.0
// Overview: the latest orbits, newest first, each figure coloured against its limit;
// trends of each figure over a chosen range with the limit drawn; the links; the open
// alerts. A click on an orbit opens it.

import { all, api, csvLink, noLinks } from './api.js';
import { el, num } from './format.js';
import { AXES, figureCell, figureHead, limitOf, listedFigures } from './figures.js';
import { plot } from './plot.js';

const RANGES = { day: 86400, week: 7 * 86400, month: 30 * 86400, all: null };

// The units of the orbits' headlines: every key but the pair's figures.
function unitsOf(orbits, figures) {
  const pair = new Set(figures.pair.map(([key]) => key));
  const names = new Set();
  for (const o of orbits) for (const k of Object.keys(o.headline ?? {})) {
    if (!pair.has(k)) names.add(k);
  }
  return [...names].sort();
}

function latestTable(orbits, rules, figures) {
  const units = unitsOf(orbits, figures);
  const head = figureHead(rules, figures.unit, ['orbit', 'start (UTC)', 'job', 'unit']);
  for (const [, title, rule] of figures.pair) {
    head.rows[0].append(el('th', { rowspan: 2 }, title));
    head.rows[2].append(el('th', { class: 'num' }, num(limitOf(rules, rule), 1)));
  }
  const body = el('tbody');
  const columns = 4 + figures.unit.length * AXES.length + figures.pair.length;
  for (const o of orbits) {
    if (o.gap) {  // orbits not received: shown, not left out
      body.append(el('tr', { class: 'gap' }, el('td', { colspan: columns },
        `${o.gap.missing_orbits} orbit(s) missing: nothing received from ${o.gap.from} to ${o.gap.to}`)));
      continue;
    }
    units.forEach((unit, i) => {
      const h = o.headline?.[unit] ?? {};
      // A partial orbit's figures are of part of it: not green, and its job says why.
      const partial = o.coverage && !o.coverage.complete;
      const row = el('tr', { class: `${i === 0 ? 'first' : ''}${partial ? ' partial' : ''}`, 'data-orbit': o.number });
      const span = units.length;
      if (i === 0) {
        row.append(
          el('td', { rowspan: span }, el('a', { href: `/orbits/@${o.id}` }, o.number)),
          el('td', { rowspan: span }, o.start),
          el('td', { rowspan: span, title: partial ? o.coverage.shortfalls.join('\n') : undefined },
            o.job?.state ?? '—', partial ? el('span', { class: 'partial-tag' }, ' partial') : ''));
      }
      row.append(el('td', {}, unit));
      for (const [key, , rule] of figures.unit) {
        for (const a of AXES) {
          row.append(figureCell(h[key]?.[a], limitOf(rules, rule, a), h[key]?.interval?.[a], false));
        }
      }
      if (i === 0) {
        for (const [key, , rule] of figures.pair) {
          const cell = figureCell(o.headline?.[key]?.value, limitOf(rules, rule),
                                  o.headline?.[key]?.interval, false);
          cell.setAttribute('rowspan', span);
          row.append(cell);
        }
      }
      row.addEventListener('click', (e) => {
        if (e.target.tagName !== 'A') location.assign(`/orbits/@${o.id}`);
      });
      body.append(row);
    });
  }
  return el('table', { class: 'figures clickable', id: 'latest' }, head, body);
}

// One trend plot per figure and axis group (x and y share a limit, z has its own).
function trends(box, orbits, rules, figures) {
  box.replaceChildren();
  // A gap (orbits not received) is a point of no value: the lines break there rather
  // than join across it.
  const done = orbits.filter((o) => o.gap || (o.headline && Object.keys(o.headline).length));
  if (!done.some((o) => !o.gap)) {
    box.append(el('p', { class: 'muted' }, 'No orbit in this range has a result yet.'));
    return;
  }
  const x = done.map((o) => Date.parse(o.gap ? o.gap.from : o.start) / 1000);
  const units = unitsOf(done, figures);
  for (const [key, title, rule] of figures.unit) {
    for (const group of [['x', 'y'], ['z']]) {
      const ys = [];
      for (const u of units) for (const a of group) {
        const at = (o) => o.headline?.[u]?.[key];
        ys.push({ label: `${u} ${a}`, values: done.map((o) => at(o)?.[a] ?? null),
                  lower: done.map((o) => at(o)?.interval?.[a]?.lower ?? null),
                  upper: done.map((o) => at(o)?.interval?.[a]?.upper ?? null) });
      }
      plot(box, { title: `${title}, ${group.join(' and ')}`, yLabel: `${title} (arcsec)`, x, ys,
                  limit: limitOf(rules, rule, group[0]), points: true });
    }
  }
  for (const [key, title, rule, f] of figures.pair) {
    plot(box, { title: `Inter-boresight ${title}`, yLabel: `${title} (${f.unit})`, x,
                ys: [{ label: 'angle', values: done.map((o) => o.headline?.[key]?.value ?? null),
                       lower: done.map((o) => o.headline?.[key]?.interval?.lower ?? null),
                       upper: done.map((o) => o.headline?.[key]?.interval?.upper ?? null) }],
                limit: limitOf(rules, rule), points: true });
  }
}

function rangeControls(onChange) {
  const form = el('form', { class: 'range' });
  for (const name of Object.keys(RANGES)) {
    form.append(el('button', { type: 'button', 'data-range': name, onclick: () => onChange(name) }, name));
  }
  const from = el('input', { type: 'datetime-local', name: 'from', 'aria-label': 'from (UTC)' });
  const to = el('input', { type: 'datetime-local', name: 'to', 'aria-label': 'to (UTC)' });
  form.append(' from ', from, ' to ', to, ' (UTC) ',
    el('button', { type: 'submit' }, 'show'));
  form.addEventListener('submit', (e) => {
    e.preventDefault();
    onChange('custom', from.value ? `${from.value}:00Z` : '', to.value ? `${to.value}:00Z` : '');
  });
  return form;
}

function linksTable(links) {
  if (!links.length) return el('p', { class: 'muted' }, noLinks());
  return el('table', { class: 'plain' },
    el('thead', {}, el('tr', {}, ['link', 'state', 'last data (UTC)'].map((t) => el('th', {}, t)))),
    el('tbody', {}, links.map((l) => el('tr', {},
      el('td', {}, l.name), el('td', { class: `state-${l.state}` }, l.state),
      el('td', {}, l.last_data_time ?? '—')))));
}

function alertsList(alerts) {
  if (!alerts.length) return el('p', { class: 'within' }, 'No alert is open.');
  return el('table', { class: 'plain', id: 'open-alerts' },
    el('thead', {}, el('tr', {}, ['id', 'severity', 'state', 'message', 'orbit'].map((t) => el('th', {}, t)))),
    el('tbody', {}, alerts.map((a) => el('tr', { class: `sev-${a.severity}` },
      el('td', {}, el('a', { href: `/alerts/${a.id}` }, a.id)), el('td', {}, a.severity),
      el('td', {}, a.state), el('td', {}, a.message),
      el('td', {}, a.last_orbit_id ? el('a', { href: `/orbits/@${a.last_orbit_id}` }, a.last_orbit) : '—')))));
}

export async function overview(main) {
  const [rules, latest, links, alerts, figures] = await Promise.all([
    api('/api/v1/alert-rules'), api('/api/v1/orbits?order=desc&limit=20'), api('/api/v1/links'),
    api('/api/v1/alerts?state=active&limit=50'), listedFigures()]);
  const trendBox = el('div', { id: 'trends', class: 'plots' });
  const csv = csvLink(el('a', { id: 'orbits-csv', download: 'staracc-orbits.csv' }, 'the orbits of this range as CSV'));
  const newest = latest.orbits[0] ? Date.parse(latest.orbits[0].start) / 1000 : null;
  const show = async (range, from = '', to = '') => {
    let q = '?limit=10000';
    if (range !== 'custom' && RANGES[range] && newest) {
      q += `&from=${Math.floor(newest - RANGES[range])}`;
    } else if (range === 'custom') {
      if (from) q += `&from=${encodeURIComponent(from)}`;
      if (to) q += `&to=${encodeURIComponent(to)}`;
    }
    csv.href = `/api/v1/orbits${q}&format=csv`;
    trendBox.replaceChildren(el('p', { class: 'muted' }, 'Loading…'));
    trends(trendBox, await all(`/api/v1/orbits${q}`, 'orbits'), rules.rules, figures);
  };
  main.replaceChildren(
    el('h1', {}, 'Overview'),
    el('section', {}, el('h2', {}, 'Open alerts'), alertsList(alerts.alerts)),
    el('section', {}, el('h2', {}, 'Latest orbits'),
      latest.orbits.length ? latestTable(latest.orbits, rules.rules, figures)
        : el('p', { class: 'muted' }, 'No orbit is stored yet.')),
    el('section', {}, el('h2', {}, 'Trends'),
      el('p', { class: 'muted' }, 'Per orbit, by its start; the dashed line is the alert limit. The range counts back from the newest orbit.'),
      rangeControls(show), el('p', {}, 'Download ', csv, '.'), trendBox),
    el('section', { id: 'links-summary' }, el('h2', {}, 'Links'), linksTable(links.links)));
  await show('week');
}
