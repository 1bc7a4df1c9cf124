// SPDX-License-Identifier: Apache-2.0
// The console's entry: one page per URL, so that a link to an orbit or an alert can be
// pasted into a report. The daemon answers every console URL with index.html.

import 'uplot/dist/uPlot.min.css';
import './style.css';
import { alertPage, alertsPage } from './alerts.js';
import { api, mission, setToken, withMission } from './api.js';
import { el } from './format.js';
import { linksPage } from './links.js';
import { orbitPage } from './orbit.js';
import { overview } from './overview.js';

const ROUTES = [
  [/^\/$/, 'overview', (main) => overview(main)],
  [/^\/orbits\/(@?\d+)$/, 'overview', (main, m) => orbitPage(main, m[1])],
  [/^\/alerts$/, 'alerts', (main) => alertsPage(main)],
  [/^\/alerts\/(\d+)$/, 'alerts', (main, m) => alertPage(main, Number(m[1]))],
  [/^\/links$/, 'links', (main) => linksPage(main)],
];

// This daemon wants a token for reads too: ask for it, keep it for the tab's session.
function tokenPrompt() {
  const input = el('input', { type: 'password', placeholder: 'token', 'aria-label': 'token', autocomplete: 'off' });
  const form = el('form', { class: 'actions' }, 'Token ', input, el('button', { type: 'submit' }, 'use'));
  form.addEventListener('submit', (e) => {
    e.preventDefault();
    setToken(input.value.trim());
    route();
  });
  return form;
}

async function route() {
  const main = document.getElementById('page');
  for (const [pattern, nav, page] of ROUTES) {
    const m = location.pathname.match(pattern);
    if (!m) continue;
    for (const a of document.querySelectorAll('nav a')) {
      a.classList.toggle('current', a.dataset.page === nav);
    }
    try {
      await page(main, m);
      // Ready once the page's first frame is painted; drawn-ms is when, counted from the
      // navigation's start (the browser test reports it).
      requestAnimationFrame(() => setTimeout(() => {
        document.body.dataset.drawnMs = String(Math.round(performance.now()));
        document.body.dataset.ready = 'yes';  // the browser test waits for this
      }));
    } catch (e) {
      main.replaceChildren(el('h1', {}, 'Cannot show this page'), el('p', { class: 'over', role: 'alert' }, e.message));
      if (e.status === 401) main.append(tokenPrompt());
      document.body.dataset.ready = 'error';
    }
    return;
  }
  main.replaceChildren(el('h1', {}, 'No such page'), el('p', {}, el('a', { href: '/' }, 'Overview')));
  document.body.dataset.ready = 'error';
}

// Every link of the page to the console or the API keeps the page's mission, those
// drawn later (a refresh, a CSV link's new range) too.
function keepMission(root) {
  if (!mission()) return;
  const fix = (a) => {
    const href = a.getAttribute('href');
    if (href?.startsWith('/') && withMission(href) !== href) a.setAttribute('href', withMission(href));
  };
  root.querySelectorAll('a[href]').forEach(fix);
  new MutationObserver((changes) => {
    for (const c of changes) {
      if (c.type === 'attributes') fix(c.target);
      for (const n of c.addedNodes) {
        if (n.nodeType !== Node.ELEMENT_NODE) continue;
        if (n.matches('a[href]')) fix(n);
        n.querySelectorAll('a[href]').forEach(fix);
      }
    }
  }).observe(root, { subtree: true, childList: true, attributes: true, attributeFilter: ['href'] });
}

// A store of several missions: a picker in the header, which opens the page again on
// the mission chosen (the daemon's own without ?mission=).
async function missionPicker() {
  let list;
  try {
    list = await api('/api/v1/missions');
  } catch {
    return;  // the page itself says what is wrong
  }
  const box = document.getElementById('mission');
  if (list.missions.length < 2) {
    box.replaceChildren();
    return;
  }
  const shown = mission() || list.default;
  const select = el('select', { id: 'mission-picker', 'aria-label': 'mission' },
    list.missions.map((m) => el('option', { value: m.name, selected: m.name === shown }, m.name || '(unnamed)')));
  select.addEventListener('change', () => {
    const url = new URL(location.href);
    url.searchParams.set('mission', select.value);
    location.assign(url);
  });
  box.replaceChildren('Mission ', select);
}

addEventListener('popstate', route);
keepMission(document.body);
missionPicker();
route();
