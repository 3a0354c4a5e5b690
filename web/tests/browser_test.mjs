// Browser test of facecap's pages (issue 10): headless Chromium (Debian's), driven by
// playwright-core, opens viewer.html (and report.html when present) from a result folder on
// disk and checks that they draw, that the timeline moves the face, and that the console stays
// free of errors.
//   node web/tests/browser_test.mjs RESULT_DIR [viewer] [report]
// checks the pages named (both when none is named). Prints one line per check and
// "N passed, N failed"; exits 1 on any failure.
import { chromium } from 'playwright-core';
import { existsSync, mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { resolve } from 'node:path';

const dir = resolve(process.argv[2] || '.');
const named = process.argv.slice(3);
const pages = named.length ? named : ['viewer', 'report'];
const executablePath = process.env.CHROMIUM || '/usr/bin/chromium';
// FACECAP_SCREENSHOTS=DIR keeps the screenshots, for a person to look at.
const keep = (name, png) => {
  if (process.env.FACECAP_SCREENSHOTS) writeFileSync(`${process.env.FACECAP_SCREENSHOTS}/${name}`, png);
};
let passed = 0;
let failed = 0;
function check(name, ok, detail = '') {
  console.log(`${ok ? 'ok' : 'FAIL'}  ${name}${detail ? `  (${detail})` : ''}`);
  if (ok) passed += 1;
  else failed += 1;
}

// Share of pixels of a PNG screenshot that differ from the most common colour: a blank canvas
// has none. Decoded in the page itself, so that no image library is needed here.
async function nonBlankShare(page, png) {
  return page.evaluate(async (base64) => {
    const image = new Image();
    image.src = `data:image/png;base64,${base64}`;
    await image.decode();
    const canvas = document.createElement('canvas');
    canvas.width = image.width;
    canvas.height = image.height;
    const context = canvas.getContext('2d');
    context.drawImage(image, 0, 0);
    const { data } = context.getImageData(0, 0, image.width, image.height);
    const counts = new Map();
    for (let i = 0; i < data.length; i += 4) {
      const key = (data[i] << 16) | (data[i + 1] << 8) | data[i + 2];
      counts.set(key, (counts.get(key) || 0) + 1);
    }
    const background = Math.max(...counts.values());
    return 1 - background / (data.length / 4);
  }, png.toString('base64'));
}

// Chromium puts its singleton socket under TMPDIR, and a Unix socket path holds at most 107
// bytes: a test's TMPDIR deep inside a build tree is too long. The browser gets a short one of
// its own, under /tmp, removed when the pages are checked.
const browserTmp = mkdtempSync('/tmp/facecap-browser-');
const browser = await chromium.launch({
  executablePath,
  headless: true,
  env: { ...process.env, TMPDIR: browserTmp },
  args: ['--no-sandbox', '--disable-gpu', '--use-gl=angle', '--use-angle=swiftshader',
         '--enable-unsafe-swiftshader', '--disable-quic', '--no-first-run',
         '--disable-background-networking', '--disable-component-update', '--disable-sync'],
});
try {
  const viewerPath = `${dir}/viewer.html`;
  if (pages.includes('viewer')) check('viewer.html exists', existsSync(viewerPath), viewerPath);
  if (pages.includes('viewer') && existsSync(viewerPath)) {
    const page = await browser.newPage({ viewport: { width: 900, height: 700 } });
    const errors = [];
    page.on('console', (message) => { if (message.type() === 'error') errors.push(message.text()); });
    page.on('pageerror', (error) => errors.push(error.message));
    const requests = [];
    page.on('request', (request) => { if (!request.url().startsWith('file:') && !request.url().startsWith('data:')) requests.push(request.url()); });
    await page.goto(`file://${viewerPath}`);
    await page.waitForSelector('body[data-ready="true"]', { timeout: 30000 }).catch(() => {});
    check('viewer loads face.glb', (await page.getAttribute('body', 'data-ready')) === 'true');
    const canvas = page.locator('#view');
    const first = await canvas.screenshot();
    const share = await nonBlankShare(page, first);
    check('3-D canvas draws', share > 0.02, `${(100 * share).toFixed(1)}% non-background pixels`);
    const frames = Number(await page.getAttribute('#timeline', 'max'));
    await page.locator('#timeline').fill(String(Math.floor(frames / 2)));
    await page.locator('#timeline').dispatchEvent('input');
    const second = await canvas.screenshot();
    keep('viewer_first.png', first);
    keep('viewer_middle.png', second);
    check('moving the slider changes the face', !first.equals(second));
    const label = await page.textContent('#frame-label');
    check('the frame label follows the slider', label.includes(`frame ${Math.floor(frames / 2)}`), label);
    // Play until the viewer reports frames played, then pause. Polled on a timer rather than
    // on animation frames, which a loaded machine gives the page few of.
    const before = Number(await page.inputValue('#timeline'));
    await page.click('#play');
    await page.waitForFunction(() => Number(document.body.dataset.framesPlayed || 0) > 0,
      null, { polling: 50, timeout: 30000 }).catch(() => {});
    await page.click('#play');
    const after = Number(await page.inputValue('#timeline'));
    const played = Number((await page.getAttribute('body', 'data-frames-played')) || 0);
    check('play advances the timeline', played > 0, `frame ${before} -> ${after}, ${played} frames played`);
    check('no network requests', requests.length === 0, requests.slice(0, 3).join(' '));
    check('no console errors', errors.length === 0, errors.slice(0, 3).join(' | '));
    await page.close();
  }

  const reportPath = `${dir}/report.html`;
  if (pages.includes('report')) check('report.html exists', existsSync(reportPath), reportPath);
  if (pages.includes('report') && existsSync(reportPath)) {
    const page = await browser.newPage({ viewport: { width: 1100, height: 900 } });
    const errors = [];
    page.on('console', (message) => { if (message.type() === 'error') errors.push(message.text()); });
    page.on('pageerror', (error) => errors.push(error.message));
    await page.goto(`file://${reportPath}`);
    await page.waitForSelector('body[data-ready="true"]', { timeout: 30000 }).catch(() => {});
    const plots = page.locator('canvas.plot');
    const count = await plots.count();
    check('report has plots', count >= 5, `${count} plots`);
    let blank = 0;
    for (let i = 0; i < count; i += 1) {
      if ((await nonBlankShare(page, await plots.nth(i).screenshot())) < 0.005) blank += 1;
    }
    check('every plot draws', count > 0 && blank === 0, `${blank} blank`);
    check('no console errors in the report', errors.length === 0, errors.slice(0, 3).join(' | '));
    keep('report.png', await page.screenshot({ fullPage: true }));
    await page.close();
  }
} finally {
  await browser.close();
  rmSync(browserTmp, { recursive: true, force: true });
}
console.log(`${passed} passed, ${failed} failed`);
process.exit(failed > 0 ? 1 : 0);
