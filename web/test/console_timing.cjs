// SPDX-License-Identifier: Apache-2.0
// How long the console's pages take to draw against a running daemon, in headless
// chromium: each page opened RUNS times, the median of the page's own drawn-ms (from
// the navigation's start to its first painted frame after the page's data is in).
//
//   node console_timing.cjs BASE_URL [RUNS]     (NODE_PATH: build/web/node_modules)
// Prints one line per page: its URL, the median and the slowest.

'use strict';
const puppeteer = require('puppeteer-core');

const [base, runsText = '5'] = process.argv.slice(2);
if (!base) {
  console.error('usage: node console_timing.cjs BASE_URL [RUNS]');
  process.exit(2);
}
const runs = Number(runsText);

async function main() {
  const latest = await (await fetch(`${base}/api/v1/orbits/latest`)).json();
  const n = latest.orbit.number;
  const pages = ['/', `/orbits/${n}`, `/orbits/${Math.max(1, Math.floor(n / 2))}`, '/alerts', '/links'];
  const browser = await puppeteer.launch({
    executablePath: process.env.CHROMIUM ?? '/usr/bin/chromium', headless: true,
    args: [...(process.getuid?.() === 0 ? ['--no-sandbox'] : []), '--disable-gpu', '--no-first-run'],
  });
  try {
    const page = await browser.newPage();
    await page.setViewport({ width: 1400, height: 1000 });
    for (const url of pages) {
      const drawn = [];
      for (let i = 0; i <= runs; ++i) {
        await page.goto(base + url, { waitUntil: 'load' });
        await page.waitForSelector('body[data-ready]', { timeout: 60000 });
        const [ready, ms] = await page.$eval('body', (b) => [b.dataset.ready, Number(b.dataset.drawnMs)]);
        if (ready !== 'yes') throw new Error(`${url}: not drawn (${ready})`);
        if (i > 0) drawn.push(ms);  // the first opening warms the browser's cache
      }
      drawn.sort((a, b) => a - b);
      console.log(`${url.padEnd(16)} drawn in ${drawn[Math.floor(drawn.length / 2)]} ms (median of ${runs}), slowest ${drawn.at(-1)} ms`);
    }
  } finally {
    await browser.close();
  }
}

main().catch((e) => {
  console.error(`console timing: ${e.stack ?? e}`);
  process.exit(1);
});
