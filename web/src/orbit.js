// SPDX-License-Identifier: Apache-2.0
// Orbit: the paper's figures and tables for one orbit, from its job's result and the
// series endpoint; each number as the API gives it.

import { api } from './api.js';
import { el, num } from './format.js';
import { AXES, figureAt, figureCell, figureHead, intervalAt, limitOf, listedFigures,
         rangeText } from './figures.js';
import { plot } from './plot.js';

function unitTable(result, rules, figures) {
  const units = Object.keys(result.units ?? {}).sort();
  return el('table', { class: 'figures', id: 'unit-figures' },
    figureHead(rules, figures, ['unit']),
    el('tbody', {}, units.map((u) => el('tr', { 'data-unit': u }, el('td', {}, u),
      figures.map(([, , rule, f]) => AXES.map((a) =>
        figureCell(figureAt(result, f, u, a), limitOf(rules, rule, a), intervalAt(result, f, u, a))))))));
}

// A figure and its 95 % interval in words: "10.16 (95 %: 6.60–21.82)".
function withRange(value, interval) {
  return interval ? `${num(value)} (95 %: ${rangeText(interval)})` : num(value);
}

function kv(rows) {
  return el('table', { class: 'plain kv' }, el('tbody', {}, rows.map(([k, v]) =>
    el('tr', {}, el('th', {}, k), el('td', { class: 'num' }, v)))));
}

function angleTable(angle, rules) {
  if (!angle) return el('p', { class: 'muted' }, 'No inter-boresight angle for this orbit.');
  const lim = limitOf(rules, 'angle_3sigma');
  return kv([
    ['raw 3σ (arcsec)', withRange(angle.angle_3sigma, angle.angle_3sigma_interval)],
    ['paper: combined / per unit (arcsec)', `${num(angle.paper?.combined)} / ${num(angle.paper?.per_unit)}`],
    ['aligned 3σ (arcsec)', el('span', { class: angle.aligned?.angle_3sigma > lim ? 'over' : 'within' },
      `${withRange(angle.aligned?.angle_3sigma, angle.aligned?.angle_3sigma_interval)} (limit ${num(lim, 1)})`)],
    ['exposure misalignment Δt rms / max (s)', `${num(angle.dt_rms_s, 3)} / ${num(angle.dt_max_s, 3)}`],
    ['orbit-period term, aligned / raw (arcsec)', `${withRange(angle.orbit_amplitude_arcsec, angle.orbit_amplitude_interval)} / ${num(angle.orbit_amplitude_raw_arcsec)}`],
    ['orbit-period term detected', angle.orbit_amplitude_detected == null ? '—'
      : `${angle.orbit_amplitude_detected ? 'yes' : 'no'} (p = ${num(angle.orbit_amplitude_p, 3)})`],
    ['mean angle (deg)', num(angle.mean_deg, 5)],
    ['samples', angle.samples],
    ...Object.entries(angle.temperature_correlation ?? {}).map(([u, c]) =>
      [`correlation with ${u} mounting temperature`, num(c.r, 3)]),
  ]);
}

function relativeSection(box, relative) {
  if (!relative || relative.reason) {
    box.append(el('p', { class: 'muted' }, relative?.reason ?? 'No relative attitude for this orbit.'));
    return;
  }
  box.append(el('table', { class: 'figures', id: 'relative-figures' },
    el('thead', {}, el('tr', {}, el('th', {}, ''), AXES.map((a) => el('th', {}, a)))),
    el('tbody', {},
      [['full band 3σ', relative.three_sigma],
       ['full band 3σ, 95 % interval', Object.fromEntries(AXES.map((a) => [a, rangeText(relative.three_sigma?.interval?.[a])]))],
       ['white 3σ', relative.white_3sigma],
       ['low-frequency 3σ', relative.low_3sigma],
       ...Object.entries(relative.per_unit ?? {}).filter(([, v]) => typeof v === 'object')
         .map(([u, v]) => [`${u} full band 3σ`, v])]
        .map(([k, v]) => el('tr', {}, el('th', {}, k), AXES.map((a) =>
          el('td', { class: 'num' }, typeof v?.[a] === 'string' ? v[a] : num(v?.[a]))))))));
  if (relative.per_unit?.assumption) {
    box.append(el('p', { class: 'muted' }, `Per-unit split: ${relative.per_unit.assumption}.`));
  }
  if (relative.per_unit_unfit?.length) {
    box.append(el('p', { class: 'muted', id: 'split-unfit' },
      `No split figure on ${relative.per_unit_unfit.join(', ')}: ${relative.per_unit_unfit_reason}.`));
  }
  const psd = relative.psd;
  if (psd?.frequency_hz?.length > 1) {
    const keep = psd.frequency_hz.map((f, i) => i).filter((i) => psd.frequency_hz[i] > 0);
    plot(box, { title: 'Spectrum of δ (Welch)', time: false, logX: true, logY: true, xLabel: 'frequency (Hz)',
                yLabel: 'PSD (arcsec²/Hz)', x: keep.map((i) => psd.frequency_hz[i]),
                ys: AXES.map((a) => ({ label: a, values: keep.map((i) => psd[a][i]) })) });
  }
}

function relativePlots(box, series, against) {
  if (!series?.time_unix?.length) return;
  for (const group of [['x', 'y'], ['z']]) {
    columnPlot(box, series, against, `Relative residuals δ ${group.join(', ')} in the ${series.frame} frame`,
               'δ (arcsec)', group);
  }
  box.append(el('p', { class: 'muted' },
    `δ: ${series.returned} of ${series.points} points, each bucket's extremes kept.`));
}

// Table 2 of the paper: NEA per attitude-star-count bin, with the fitted k/√N.
function starTable(box, result) {
  for (const [u, r] of Object.entries(result.units ?? {})) {
    const s = r.stars;
    if (!s?.nea_by_attitude_stars?.length) continue;
    const bins = s.nea_by_attitude_stars;
    box.append(el('h3', {}, `${u}: NEA by attitude star count`),
      el('table', { class: 'plain', 'data-unit': u },
        el('thead', {}, el('tr', {}, ['attitude stars', 'mean', 'samples', ...AXES.map((a) => `NEA ${a}`),
          ...AXES.map((a) => `k/√N ${a}`)].map((t) => el('th', {}, t)))),
        el('tbody', {}, bins.map((b) => el('tr', {}, el('td', {}, b.stars ?? '—'),
          el('td', { class: 'num' }, num(b.mean_stars)),
          el('td', { class: 'num' }, b.samples ?? '—'),
          AXES.map((a) => el('td', { class: 'num' }, num(b.nea?.[a]))),
          AXES.map((a) => el('td', { class: 'num' }, num(s.fit?.k?.[a] / Math.sqrt(b.mean_stars)))))))));
    // Bins with samples, by their mean star count (a plot's x must rise).
    const order = bins.map((b, i) => i).filter((i) => typeof bins[i].mean_stars === 'number')
      .sort((i, j) => bins[i].mean_stars - bins[j].mean_stars);
    plot(box, { title: `${u}: NEA against attitude stars, with the fitted k/√N`, time: false,
                xLabel: 'attitude stars (mean of the bin)', yLabel: 'NEA 3σ (arcsec)', points: true,
                x: order.map((i) => bins[i].mean_stars),
                ys: [...AXES.map((a) => ({ label: `NEA ${a}`, values: order.map((i) => bins[i].nea?.[a] ?? null) })),
                     ...AXES.map((a) => ({ label: `k/√N ${a}`,
                                           values: order.map((i) => s.fit?.k?.[a] / Math.sqrt(bins[i].mean_stars)) }))] });
  }
}

// Every series of the orbit in one request (the API loads the orbit once for all).
const KINDS = 'attitude,nea,stars,residuals,temperatures,angle,relative';
async function seriesOf(n) {
  try {
    return (await api(`/api/v1/orbits/${n}/series?kind=${KINDS}&max_points=3000`)).series;
  } catch (e) {
    if (e.status === 400 || e.status === 404) return [];
    throw e;
  }
}
const find = (all, kind, tracker = null) => all.find((s) => s.kind === kind && s.tracker === tracker);

// The x axis of the orbit's plots: UTC time or the argument of latitude (paper Fig. 2
// has both).
const AGAINST = {
  time: { key: 'time_unix', label: 'time (UTC)', time: true },
  arg_lat: { key: 'arg_lat_deg', label: 'argument of latitude (deg)', time: false },
};

function columnPlot(box, s, against, title, yLabel, columns, extra = {}) {
  if (!s?.time_unix?.length) return;
  const ax = AGAINST[against];
  plot(box, { title, yLabel, x: s[ax.key], xLabel: ax.label, time: ax.time,
              ys: columns.map((c) => ({ label: c, values: s[c] })), ...extra });
}

// Fig. 2 and Fig. 3 of the paper for one unit: its quaternion, NEA increments, star
// counts, valid flag and gray value, and its sliding-window residuals.
function unitFigures(box, all, unit, against) {
  const q = find(all, 'attitude', unit);
  const nea = find(all, 'nea', unit);
  const stars = find(all, 'stars', unit);
  const residuals = find(all, 'residuals', unit);
  const fig2 = el('div', { class: 'plots' });
  const fig3 = el('div', { class: 'plots' });
  box.append(el('h3', {}, `${unit}: Fig. 2, attitude, NEA increments and stars`), fig2,
    el('h3', {}, `${unit}: Fig. 3, sliding-window residuals`), fig3);
  columnPlot(fig2, q, against, `${unit} quaternion`, 'component', ['q0', 'q1', 'q2', 'q3']);
  columnPlot(fig2, nea, against, `${unit} NEA increments x, y`, 'increment (arcsec)', ['x', 'y']);
  columnPlot(fig2, nea, against, `${unit} NEA increments z`, 'increment (arcsec)', ['z']);
  columnPlot(fig2, stars, against, `${unit} star counts`, 'stars', ['detected', 'guide', 'attitude']);
  columnPlot(fig2, q, against, `${unit} valid flag`, 'valid (1) or not (0)', ['valid']);
  columnPlot(fig2, stars, against, `${unit} gray value`, 'gray value (DN)', ['gray_dn']);
  columnPlot(fig3, residuals, against, `${unit} residuals x, y`, 'residual (arcsec)', ['x', 'y']);
  columnPlot(fig3, residuals, against, `${unit} residuals z`, 'residual (arcsec)', ['z']);
}

// Fig. 4: the angle over the orbit, raw and aligned, and the mounting temperatures.
function angleFigures(box, all, units, against) {
  const angle = find(all, 'angle');
  if (angle?.time_unix?.length) {
    columnPlot(box, angle, against, 'Inter-boresight angle α − nominal, raw and aligned',
               'α − nominal (arcsec)', ['raw', 'aligned'], { points: true });
  } else if (angle?.reason) {
    box.append(el('p', { class: 'muted' }, `Angle: ${angle.reason}`));
  }
  const ax = AGAINST[against];
  const ys = [];
  let x = null;
  for (const u of units) {
    const t = find(all, 'temperatures', u);
    if (!t?.time_unix?.length) continue;
    // One x axis for the plot: each unit's values on the first unit's samples.
    if (!x) x = t;
    const at = new Map(t.time_unix.map((v, i) => [v, t.mount_c[i]]));
    ys.push({ label: `${u} mounting`, values: x.time_unix.map((v) => at.get(v) ?? null) });
  }
  if (x) {
    plot(box, { title: 'Mounting temperatures', yLabel: 'temperature (°C)', x: x[ax.key],
                xLabel: ax.label, time: ax.time, ys, points: true });
  }
}

// The orbit's series plots, drawn again when the x axis changes.
function seriesPlots(box, all, units, against) {
  box.angle.replaceChildren();
  box.units.replaceChildren();
  box.relative.replaceChildren();
  angleFigures(box.angle, all, units, against);
  for (const u of units) unitFigures(box.units, all, u, against);
  relativePlots(box.relative, find(all, 'relative'), against);
}

function parameters(p, prefix = '') {
  const rows = [];
  for (const [k, v] of Object.entries(p ?? {})) {
    if (v && typeof v === 'object' && !Array.isArray(v)) rows.push(...parameters(v, `${prefix}${k}.`));
    else rows.push([`${prefix}${k}`, String(v)]);
  }
  return rows;
}

// The orbits just before and after one in time, those the store has (numbers may skip
// or repeat: docs/store.md, "Orbit identity"); the list's cursor is an orbit's start.
async function neighbours(orbit) {
  const start = Date.parse(orbit.start) / 1000;
  const [before, after] = await Promise.all([
    api(`/api/v1/orbits?order=desc&limit=1&cursor=${start - 0.001}`),
    api(`/api/v1/orbits?limit=1&cursor=${start + 0.001}`)]);
  return [before.orbits[0], after.orbits[0]];
}

// An orbit number that several orbits have: the page lists them, each by its id.
function candidatesPage(main, n, e) {
  main.replaceChildren(el('h1', {}, `Orbit ${n}`),
    el('p', {}, e.message),
    el('ul', { id: 'candidates' }, (e.candidates ?? []).map((c) =>
      el('li', {}, el('a', { href: `/orbits/${c.ref}` }, `orbit ${c.number} from ${c.start}`)))));
}

export async function orbitPage(main, ref) {
  let data, rules, listed;
  try {
    [data, rules, listed] = await Promise.all([api(`/api/v1/orbits/${ref}`), api('/api/v1/alert-rules'),
      listedFigures()]);
  } catch (e) {
    if (e.status === 409) return candidatesPage(main, ref, e);
    throw e;
  }
  const { orbit, job, result } = data;
  const n = `@${orbit.id}`;
  const [before, after] = await neighbours(orbit);
  const nav = el('p', { class: 'pager' },
    before ? el('a', { href: `/orbits/@${before.id}`, rel: 'prev' }, `← orbit ${before.number}`) : '', ' ',
    after ? el('a', { href: `/orbits/@${after.id}`, rel: 'next' }, `orbit ${after.number} →`) : '');
  main.replaceChildren(
    el('h1', {}, `Orbit ${orbit.number}`), nav,
    kv([['start (UTC)', orbit.start], ['end (UTC)', orbit.end], ['id', n],
        ['closed', !orbit.closed ? 'no: its end has not passed yet'
          : result?.coverage?.end ? `yes: it ends ${result.coverage.end}` : 'yes'],
        ['coverage', !result?.coverage ? '—' : result.coverage.complete ? 'the whole orbit'
          : `partial: ${result.coverage.shortfalls.join('; ')}`],
        ...(result?.coverage?.alerts ? [['alerts', result.coverage.alerts]] : []),
        ['job', job ? `${job.state}${job.duration_s ? `, ${num(job.duration_s * 1000, 0)} ms` : ''}` : 'none']]));
  if (!result) {
    main.append(el('p', { class: 'muted' }, 'This orbit has no result yet.'));
    return;
  }
  const all = await seriesOf(n);
  const units = Object.keys(result.units ?? {}).sort();
  const box = { angle: el('div', { class: 'plots' }), units: el('div', { id: 'unit-series' }),
                relative: el('div', { class: 'plots' }) };
  const rel = el('section', {}, el('h2', {}, 'Relative attitude of the pair (METHODS §7)'));
  relativeSection(rel, result.relative);
  rel.append(box.relative);
  const stars = el('section', {}, el('h2', {}, 'Table 2: NEA by star count'));
  starTable(stars, result);
  const angle = el('section', {}, el('h2', {}, 'Inter-boresight angle (Fig. 4)'),
    angleTable(result.angle, rules.rules), box.angle);
  const picker = el('select', { id: 'against' },
    el('option', { value: 'time' }, 'time (UTC)'), el('option', { value: 'arg_lat' }, 'argument of latitude'));
  picker.addEventListener('change', () => seriesPlots(box, all, units, picker.value));
  const figures = el('section', {}, el('h2', {}, 'Each unit over the orbit (Fig. 2 and 3)'), box.units);
  main.append(
    el('section', {}, el('h2', {}, 'Per unit (arcsec; the limits are the alert rules\')'), unitTable(result, rules.rules, listed.unit)),
    el('p', { class: 'controls' }, el('label', {}, 'Plot against ', picker)),
    angle, rel, figures, stars,
    el('section', {}, el('h2', {}, 'Parameters'), kv(parameters(result.parameters))));
  seriesPlots(box, all, units, 'time');
}
