// Not a test: the time from opening an exported file (boldray export) to its first picture, in
// Debian's headless Chromium, network off; the median of N opens.
//   node web/tests/first_picture.mjs FILE.html [N]
import {resolve} from 'node:path';

import {chromium} from 'playwright-core';

const file = resolve(process.argv[2]);
const runs = Number(process.argv[3] || 3);
const b = await chromium.launch({executablePath: '/usr/bin/chromium', args: ['--no-sandbox', '--disable-gpu']});
const times = [];
try {
  for (let i = 0; i < runs; ++i) {
    const context = await b.newContext({offline: true});
    const page = await context.newPage();
    await page.goto('file://' + file);
    await page.waitForFunction(() => window.boldray && window.boldray.firstFrameMs, null, {timeout: 120000});
    times.push(await page.evaluate(() => window.boldray.firstFrameMs));
    await context.close();
  }
} finally {
  await b.close();
}
times.sort((x, y) => x - y);
console.log(JSON.stringify({file, runs, medianMs: Math.round(times[Math.floor(runs / 2)]), ms: times.map(Math.round)}));
