// Shared by the browser tests: Debian's Chromium driven by playwright-core (from web/node_modules,
// no browser download), the dhik binary, and pages written by `dhik view`.
import { execFileSync } from 'node:child_process';
import { mkdtempSync, rmSync } from 'node:fs';
import { createRequire } from 'node:module';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { after, before } from 'node:test';

const require = createRequire(new URL('../../web/package.json', import.meta.url));
const { chromium } = require('playwright-core');

export const dhik = process.env.DHIK || new URL('../../build/dhik', import.meta.url).pathname;
export const chromiumPath = process.env.DHIK_CHROMIUM || '/usr/bin/chromium';
export const scratch = mkdtempSync(join(tmpdir(), 'dhik-browser-'));

/// Runs dhik with arguments; returns stdout (throws on a non-zero exit).
export const run = (...args) => execFileSync(dhik, args, { encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'] });

/// `dhik view ARGS -o scratch/NAME.html`; returns the file's path.
export function writeView(name, ...args) {
  const file = join(scratch, `${name}.html`);
  run('view', ...args, '-o', file);
  return file;
}

/// One headless Chromium for a test file, with a fresh profile and no network services.
export async function launch() {
  const profile = mkdtempSync(join(tmpdir(), 'dhik-chromium-'));
  const context = await chromium.launchPersistentContext(profile, {
    executablePath: chromiumPath,
    headless: true,
    viewport: { width: 1200, height: 760 },
    args: [
      '--no-sandbox',
      '--enable-unsafe-swiftshader',
      '--use-angle=swiftshader',
      '--disable-background-networking',
      '--disable-component-update',
      '--no-first-run',
      '--disable-sync',
      '--disable-quic',
    ],
  });
  return {
    context,
    async close() {
      await context.close();
      rmSync(profile, { recursive: true, force: true });
    },
  };
}

/// Opens a page from file:// and waits for the view to be ready; `errors` collects console errors
/// and uncaught exceptions, `requests` every URL the page asked for.
export async function open(context, file) {
  const page = await context.newPage();
  const errors = [];
  const requests = [];
  page.on('console', (m) => {
    if (m.type() === 'error') errors.push(m.text());
  });
  page.on('pageerror', (e) => errors.push(String(e)));
  page.on('request', (r) => requests.push(r.url()));
  await page.goto(`file://${file}`);
  await page.waitForFunction(() => window.dhikViewReady === true, null, { timeout: 20000 });
  return { page, errors, requests };
}

/// Compares screenshots (PNG buffers) pixel by pixel, decoded by the browser itself (a 2D canvas),
/// not by three.js: how many pixels of `png` differ from the background colour, and (given `other`)
/// how many differ between the two, each by more than `tolerance` in some channel.
export async function comparePixels(page, png, { background, other = null, tolerance = 12 }) {
  return page.evaluate(
    async ({ a, b, bg, tol }) => {
      const decode = async (data) => {
        const img = new Image();
        img.src = `data:image/png;base64,${data}`;
        await img.decode();
        const canvas = document.createElement('canvas');
        canvas.width = img.width;
        canvas.height = img.height;
        const ctx = canvas.getContext('2d');
        ctx.drawImage(img, 0, 0);
        return ctx.getImageData(0, 0, img.width, img.height).data;
      };
      const differs = (p, i, q, j) =>
        Math.abs(p[i] - q[j]) > tol || Math.abs(p[i + 1] - q[j + 1]) > tol || Math.abs(p[i + 2] - q[j + 2]) > tol;
      const pa = await decode(a);
      const pb = b ? await decode(b) : null;
      let nonBackground = 0;
      let changed = 0;
      for (let i = 0; i < pa.length; i += 4) {
        if (differs(pa, i, bg, 0)) ++nonBackground;
        if (pb && differs(pa, i, pb, i)) ++changed;
      }
      return { nonBackground, changed, total: pa.length / 4 };
    },
    { a: png.toString('base64'), b: other ? other.toString('base64') : null, bg: background, tol: tolerance },
  );
}

/// One browser for the test file: started before its tests, closed after them.
export function useBrowser() {
  const holder = {};
  before(async () => {
    holder.browser = await launch();
    holder.context = holder.browser.context;
  });
  after(async () => {
    await holder.browser?.close();
    cleanUp();
  });
  return holder;
}

export function cleanUp() {
  rmSync(scratch, { recursive: true, force: true });
}
