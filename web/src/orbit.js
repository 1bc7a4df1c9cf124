// Orbit: the paper's figures and tables for one orbit, from its job's result and the
// series endpoint; each number as the API gives it.

import { api } from './api.js';
import { el, num } from './format.js';
import { AXES, figureCell, figureHead, limitOf, UNIT_FIGURES } from './figures.js';
import { plot } from './plot.js';

function unitTable(result, rules) {
  const units = Object.keys(result.units ?? {}).sort();
  return el('table', { class: 'figures', id: 'unit-figures' },
    figureHead(rules, UNIT_FIGURES, ['unit']),
    el('tbody', {}, units.map((u) => el('tr', { 'data-unit': u }, el('td', {}, u),
      UNIT_FIGURES.map(([key, , rule]) => AXES.map((a) =>
        figureCell(result.units[u][key]?.[a], limitOf(rules, rule, a))))))));
}

function kv(rows) {
  return el('table', { class: 'plain kv' }, el('tbody', {}, rows.map(([k, v]) =>
    el('tr', {}, el('th', {}, k), el('td', { class: 'num' }, v)))));
}

function angleTable(angle, rules) {
  if (!angle) return el('p', { class: 'muted' }, 'No inter-boresight angle for this orbit.');
  const lim = limitOf(rules, 'angle_3sigma');
  return kv([
    ['raw 3σ (arcsec)', num(angle.angle_3sigma)],
    ['paper: combined / per unit (arcsec)', `${num(angle.paper?.combined)} / ${num(angle.paper?.per_unit)}`],
    ['aligned 3σ (arcsec)', el('span', { class: angle.aligned?.angle_3sigma > lim ? 'over' : 'within' },
      `${num(angle.aligned?.angle_3sigma)} (limit ${num(lim, 1)})`)],
    ['exposure misalignment Δt rms / max (s)', `${num(angle.dt_rms_s, 3)} / ${num(angle.dt_max_s, 3)}`],
    ['orbit-period term, aligned / raw (arcsec)', `${num(angle.orbit_amplitude_arcsec)} / ${num(angle.orbit_amplitude_raw_arcsec)}`],
    ['mean angle (deg)', num(angle.mean_deg, 5)],
    ['samples', angle.samples],
    ...Object.entries(angle.temperature_correlation ?? {}).map(([u, c]) =>
      [`correlation with ${u} mounting temperature`, num(c.r, 3)]),
  ]);
}

function relativeSection(box, relative, series) {
  if (!relative || relative.reason) {
    box.append(el('p', { class: 'muted' }, relative?.reason ?? 'No relative attitude for this orbit.'));
    return;
  }
  box.append(el('table', { class: 'figures', id: 'relative-figures' },
    el('thead', {}, el('tr', {}, el('th', {}, ''), AXES.map((a) => el('th', {}, a)))),
    el('tbody', {},
      [['full band 3σ', relative.three_sigma], ['white 3σ', relative.white_3sigma],
       ['low-frequency 3σ', relative.low_3sigma],
       ...Object.entries(relative.per_unit ?? {}).filter(([, v]) => typeof v === 'object')
         .map(([u, v]) => [`${u} full band 3σ`, v])]
        .map(([k, v]) => el('tr', {}, el('th', {}, k), AXES.map((a) => el('td', { class: 'num' }, num(v?.[a]))))))));
  if (relative.per_unit?.assumption) {
    box.append(el('p', { class: 'muted' }, `Per-unit split: ${relative.per_unit.assumption}.`));
  }
  if (series?.time_unix?.length) {
    const note = `${series.returned} of ${series.points} points, each bucket's extremes kept`;
    for (const group of [['x', 'y'], ['z']]) {
      plot(box, { title: `Relative residuals δ ${group.join(', ')} in the ${series.frame} frame`,
                  yLabel: 'δ (arcsec)', x: series.time_unix,
                  ys: group.map((a) => ({ label: a, values: series[a] })) });
    }
    box.append(el('p', { class: 'muted' }, `δ: ${note}.`));
  }
  const psd = relative.psd;
  if (psd?.frequency_hz?.length > 1) {
    const keep = psd.frequency_hz.map((f, i) => i).filter((i) => psd.frequency_hz[i] > 0);
    plot(box, { title: 'Spectrum of δ (Welch)', time: false, logX: true, logY: true, xLabel: 'frequency (Hz)',
                yLabel: 'PSD (arcsec²/Hz)', x: keep.map((i) => psd.frequency_hz[i]),
                ys: AXES.map((a) => ({ label: a, values: keep.map((i) => psd[a][i]) })) });
  }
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

// A series of the orbit; null where the orbit has none of that kind.
async function seriesOf(n, kind, unit) {
  try {
    return await api(`/api/v1/orbits/${n}/series?kind=${kind}&unit=${encodeURIComponent(unit)}&max_points=4000`);
  } catch (e) {
    if (e.status === 400 || e.status === 404) return null;
    throw e;
  }
}

const columnPlot = (box, s, title, yLabel, columns, extra = {}) => {
  if (!s?.time_unix?.length) return;
  plot(box, { title, yLabel, x: s.time_unix, ys: columns.map((c) => ({ label: c, values: s[c] })), ...extra });
};

// Fig. 2 and Fig. 3 of the paper for one unit: its quaternion, NEA increments, star
// counts, valid flag and gray value, and its sliding-window residuals, against time.
// The series are fetched one after another: each is computed on the API's bounded
// analysis threads.
async function unitFigures(box, n, unit) {
  const q = await seriesOf(n, 'attitude', unit);
  const nea = await seriesOf(n, 'nea', unit);
  const stars = await seriesOf(n, 'stars', unit);
  const residuals = await seriesOf(n, 'residuals', unit);
  const fig2 = el('div', { class: 'plots' });
  const fig3 = el('div', { class: 'plots' });
  box.append(el('h3', {}, `${unit}: Fig. 2, attitude, NEA increments and stars`), fig2,
    el('h3', {}, `${unit}: Fig. 3, sliding-window residuals`), fig3);
  columnPlot(fig2, q, `${unit} quaternion`, 'component', ['q0', 'q1', 'q2', 'q3']);
  columnPlot(fig2, nea, `${unit} NEA increments x, y`, 'increment (arcsec)', ['x', 'y']);
  columnPlot(fig2, nea, `${unit} NEA increments z`, 'increment (arcsec)', ['z']);
  columnPlot(fig2, stars, `${unit} star counts`, 'stars', ['detected', 'guide', 'attitude']);
  columnPlot(fig2, q, `${unit} valid flag`, 'valid (1) or not (0)', ['valid']);
  columnPlot(fig2, stars, `${unit} gray value`, 'gray value (DN)', ['gray_dn']);
  columnPlot(fig3, residuals, `${unit} residuals x, y`, 'residual (arcsec)', ['x', 'y']);
  columnPlot(fig3, residuals, `${unit} residuals z`, 'residual (arcsec)', ['z']);
}

async function temperatures(box, n, units) {
  const ys = [];
  let x = null;
  for (const u of units) {
    const t = await seriesOf(n, 'temperatures', u);
    if (!t?.time_unix?.length) continue;
    // One time axis for the plot: each unit's values on the first unit's times.
    if (!x) x = t.time_unix;
    const at = new Map(t.time_unix.map((v, i) => [v, t.mount_c[i]]));
    ys.push({ label: `${u} mounting`, values: x.map((v) => at.get(v) ?? null) });
  }
  if (x) plot(box, { title: 'Mounting temperatures', yLabel: 'temperature (°C)', x, ys, points: true });
}

function parameters(p, prefix = '') {
  const rows = [];
  for (const [k, v] of Object.entries(p ?? {})) {
    if (v && typeof v === 'object' && !Array.isArray(v)) rows.push(...parameters(v, `${prefix}${k}.`));
    else rows.push([`${prefix}${k}`, String(v)]);
  }
  return rows;
}

export async function orbitPage(main, n) {
  const [data, rules] = await Promise.all([api(`/api/v1/orbits/${n}`), api('/api/v1/alert-rules')]);
  const { orbit, job, result } = data;
  const nav = el('p', { class: 'pager' },
    n > 1 ? el('a', { href: `/orbits/${n - 1}` }, `← orbit ${n - 1}`) : '', ' ',
    el('a', { href: `/orbits/${n + 1}` }, `orbit ${n + 1} →`));
  main.replaceChildren(
    el('h1', {}, `Orbit ${orbit.number}`), nav,
    kv([['start (UTC)', orbit.start], ['end (UTC)', orbit.end],
        ['complete', orbit.complete ? 'yes' : 'no'], ['partial', orbit.partial ? 'yes' : 'no'],
        ['job', job ? `${job.state}${job.duration_s ? `, ${num(job.duration_s * 1000, 0)} ms` : ''}` : 'none']]));
  if (!result) {
    main.append(el('p', { class: 'muted' }, 'This orbit has no result yet.'));
    return;
  }
  let series = null;
  try {
    series = await api(`/api/v1/orbits/${n}/series?kind=relative&max_points=3000`);
  } catch (e) {
    if (e.status !== 404 && e.status !== 422) throw e;
  }
  const rel = el('section', {}, el('h2', {}, 'Relative attitude of the pair (METHODS §7)'));
  relativeSection(rel, result.relative, series);
  const stars = el('section', {}, el('h2', {}, 'Table 2: NEA by star count'));
  starTable(stars, result);
  const units = Object.keys(result.units ?? {}).sort();
  const angle = el('section', {}, el('h2', {}, 'Inter-boresight angle (Fig. 4)'), angleTable(result.angle, rules.rules));
  const figures = el('section', { id: 'unit-series' }, el('h2', {}, 'Each unit against time (Fig. 2 and 3)'));
  main.append(
    el('section', {}, el('h2', {}, 'Per unit (arcsec; the limits are the alert rules\')'), unitTable(result, rules.rules)),
    angle, rel, figures, stars,
    el('section', {}, el('h2', {}, 'Parameters'), kv(parameters(result.parameters))));
  await temperatures(angle, n, units);
  for (const u of units) await unitFigures(figures, n, u);
}
