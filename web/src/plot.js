// SPDX-License-Identifier: Apache-2.0
// Time-series plots with uPlot (made for long series: an orbit is 2,850 samples a
// unit, a relative series 43,000 points a day). Times are UTC; every axis is labelled
// with its unit; a limit is drawn as a dashed red line.

import uPlot from 'uplot';

const COLOURS = ['#1f77b4', '#d62728', '#2ca02c', '#9467bd', '#ff7f0e', '#17becf'];

function utc(ts) {
  return uPlot.tzDate(new Date(ts * 1000), 'Etc/UTC');
}

// Tick labels in UTC, 24 h: "HH:MM:SS" within ten minutes, "HH:MM" within a day,
// "MM-DD HH:MM" beyond, the date alone beyond a month.
function utcTicks(u, splits) {
  const span = splits.length > 1 ? splits[splits.length - 1] - splits[0] : 0;
  return splits.map((v) => {
    const t = new Date(v * 1000).toISOString();
    if (span > 30 * 86400) return t.slice(0, 10);
    if (span > 86400) return `${t.slice(5, 10)} ${t.slice(11, 16)}`;
    return span > 600 ? t.slice(11, 16) : t.slice(11, 19);
  });
}

// Draws `limit` (a number) across the plot.
function limitLine(limit) {
  return {
    hooks: {
      draw: [
        (u) => {
          if (typeof limit !== 'number') return;
          const y = u.valToPos(limit, 'y', true);
          const ctx = u.ctx;
          ctx.save();
          ctx.strokeStyle = '#c00';
          ctx.setLineDash([6, 4]);
          ctx.lineWidth = 1.5;
          ctx.beginPath();
          ctx.moveTo(u.bbox.left, y);
          ctx.lineTo(u.bbox.left + u.bbox.width, y);
          ctx.stroke();
          ctx.restore();
        },
      ],
    },
  };
}

// Error bars: each point's 95 % interval (a series' `lower` and `upper`, null where a
// point has none) as a vertical line in the series' colour.
function errorBars(ys) {
  return {
    hooks: {
      draw: [
        (u) => {
          const ctx = u.ctx;
          ctx.save();
          ctx.lineWidth = 1;
          ys.forEach((s, i) => {
            if (!s.lower || !s.upper || !u.series[i + 1].show) return;
            ctx.strokeStyle = s.colour ?? COLOURS[i % COLOURS.length];
            ctx.globalAlpha = 0.5;
            ctx.beginPath();
            u.data[0].forEach((xv, k) => {
              const lo = s.lower[k], hi = s.upper[k];
              if (typeof lo !== 'number' || typeof hi !== 'number') return;
              const px = u.valToPos(xv, 'x', true);
              ctx.moveTo(px, u.valToPos(lo, 'y', true));
              ctx.lineTo(px, u.valToPos(hi, 'y', true));
            });
            ctx.stroke();
          });
          ctx.restore();
        },
      ],
    },
  };
}

// Plots are made when they come near the screen, not all at once: an orbit page has
// some thirty, and making each one lays the page out again. Before printing (an orbit
// page goes into reports) every plot is made.
const HEIGHT = 260;
let observer = null;
function whenNear(box) {
  if (!('IntersectionObserver' in window)) {
    box.draw();
    return;
  }
  observer ??= new IntersectionObserver((entries) => {
    for (const e of entries) {
      if (!e.isIntersecting) continue;
      observer.unobserve(e.target);
      e.target.draw();
    }
  }, { rootMargin: '200px 0px' });
  observer.observe(box);
}
addEventListener('beforeprint', () => {
  for (const box of document.querySelectorAll('.plot')) box.draw?.();
});

// A plot in `parent`: `x` the times (unix seconds, or any number with xLabel), `ys`
// the series as {label, values}; points as well as lines when `points`, steps instead
// of lines when `steps`. The box holds
// the title as data-title; its uplot, once drawn, has the data the browser test
// compares with the API's, and box.draw() draws it now.
export function plot(parent, { title, xLabel = 'time (UTC)', yLabel, x, ys, limit, points = false,
                               time = true, width, logX = false, logY = false, steps = false }) {
  const box = document.createElement('div');
  box.className = 'plot';
  box.dataset.title = title;
  const w = width ?? 640;
  box.style.minWidth = `${w}px`;
  box.style.minHeight = `${HEIGHT + 60}px`;  // the title and legend too, so nothing moves
  parent.append(box);
  let yRange;
  if (typeof limit === 'number') {
    yRange = (u, min, max) => [Math.min(min, 0), Math.max(max, limit * 1.1)];
  }
  const opts = {
    title,
    width: w,
    height: HEIGHT,
    tzDate: utc,
    scales: {
      x: logX ? { time: false, distr: 3 } : { time },
      y: logY ? { distr: 3 } : yRange ? { range: yRange } : {},
    },
    axes: [
      { label: xLabel, values: time ? utcTicks : undefined, space: 70 },
      { label: yLabel, size: 60 },
    ],
    series: [
      { label: time ? 'UTC' : xLabel, value: time ? (u, v) => (v == null ? '—' : new Date(v * 1000).toISOString()) : undefined },
      ...ys.map((s, i) => ({
        label: s.label,
        stroke: s.colour ?? COLOURS[i % COLOURS.length],
        width: 1.25,
        points: { show: points, size: 4 },
        spanGaps: false,
        // A value that holds from its x to the next (a rate over an interval).
        ...(steps ? { paths: uPlot.paths.stepped({ align: 1 }) } : {}),
      })),
    ],
    plugins: [limitLine(limit), errorBars(ys)],
  };
  box.draw = () => {
    box.uplot ??= new uPlot(opts, [x, ...ys.map((s) => s.values)], box);
    return box.uplot;
  };
  whenNear(box);
  return box;
}
