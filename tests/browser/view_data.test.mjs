// `dhik view`'s data in headless Chromium: configurations to switch between (--configurations, the
// --pose solution, then --all's every solution), a path animated with a time slider (--path), a
// target, and names that would break the page if they were not escaped.
import assert from 'node:assert/strict';
import { readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { test } from 'node:test';
import { fileURLToPath } from 'node:url';
import { open, run, scratch, useBrowser, writeView } from './support.mjs';

const data = (name) => fileURLToPath(new URL(`../data/${name}`, import.meta.url));
const maxDifference = (a, b) => Math.max(...a.map((v, k) => Math.abs(v - b[k])));

const browser = useBrowser();

test('--configurations: a results file of dhik ik --targets gives one switchable configuration per target', { timeout: 60000 }, async () => {
  const results = join(scratch, 'results.csv');
  run('ik', 'puma560', '--targets', data('targets_puma560.csv'), '--budget-ms', '0', '--out', results);
  const rows = readFileSync(results, 'utf8').trim().split('\n');
  const header = rows[0].split(',');
  const want = rows.slice(1).map((r) => {
    const cells = r.split(',');
    return header.flatMap((h, k) => (/^q\d+$/.test(h) ? [Number(cells[k])] : []));
  });
  assert.equal(want.length, 3);
  const { page, errors } = await open(browser.context, writeView('configurations', 'puma560', '--q', '0', '0', '0', '0', '0', '0', '--configurations', results));
  assert.deepEqual(errors, []);
  const shown = await page.evaluate(() => window.dhikView.configurations());
  assert.equal(shown.length, 1 + want.length, '--q and one per row');
  assert.equal(await page.locator('#configurations button').count(), 1 + want.length);
  assert.deepEqual(shown.map((c) => c.label), ['--q', 'row 1 (converged)', 'row 2 (converged)', 'row 3 (converged)']);
  for (let k = 0; k < want.length; ++k) {
    await page.locator('#configurations button').nth(k + 1).click();
    assert.equal(await page.evaluate(() => window.dhikView.currentConfiguration()), k + 1);
    const q = await page.evaluate(() => window.dhikView.jointValues());
    assert.ok(maxDifference(q, want[k]) <= 1e-9, `row ${k + 1}: ${q} vs ${want[k]}`);
    const reference = JSON.parse(run('fk', 'puma560', ...want[k].map(String), '--json'));
    assert.ok(maxDifference(await page.evaluate(() => window.dhikView.tool()), reference.matrix.flat()) <= 1e-9);
  }
  await page.close();
});

test('--path: one step per row, a time slider, and each step at its q', { timeout: 60000 }, async () => {
  const steps = 40;
  const lines = ['time,q1,q2,q3,q4,q5,q6,q7'];
  for (let k = 0; k < steps; ++k) {
    const s = k / (steps - 1);
    lines.push([0.05 * k, 60 * s - 30, 40 * s - 20, 10, -90 + 30 * s, 5, 90, 45 * s].map((v) => v.toFixed(6)).join(','));
  }
  const file = join(scratch, 'path.csv');
  writeFileSync(file, lines.join('\n') + '\n');
  const { page, errors } = await open(browser.context, writeView('path', 'panda', '--path', file));
  assert.deepEqual(errors, []);
  assert.equal(await page.evaluate(() => window.dhikView.pathLength()), steps);
  assert.equal(await page.getAttribute('#path-time', 'max'), String(steps - 1));
  for (const k of [0, 17, steps - 1]) {
    await page.$eval('#path-time', (input, value) => {
      input.value = String(value);
      input.dispatchEvent(new Event('input'));
    }, k);
    const want = lines[k + 1].split(',').slice(1).map(Number);
    const q = await page.evaluate(() => window.dhikView.jointValues());
    assert.ok(maxDifference(q, want) <= 1e-9, `step ${k}: ${q} vs ${want}`);
    const reference = JSON.parse(run('fk', 'panda', ...want.map(String), '--json'));
    assert.ok(maxDifference(await page.evaluate(() => window.dhikView.tool()), reference.matrix.flat()) <= 1e-9);
    assert.match(await page.textContent('#path'), new RegExp(`time ${Number((0.05 * k).toFixed(6))} \\(${k + 1}/${steps}\\)`));
  }
  // Evenly timed: the playback steps evenly, each step 1/40 of it.
  const evenly = await page.evaluate(() => [0, 0.01, 0.03, 0.26, 0.51, 0.999].map((f) => window.dhikView.pathIndexAt(f)));
  assert.deepEqual(evenly, [0, 0, 1, 10, 20, 39]);
  await page.close();
});

test('--path: playing follows the times, a long step shown for long', { timeout: 60000 }, async () => {
  // Steps at 0, 0.1, 0.2, 0.3 and 10 s: the fourth shows until 10, the last for the mean step (2.5),
  // so the playback's 12.5 s split 0.1 / 0.1 / 0.1 / 9.7 / 2.5 (it stepped evenly, a fifth each).
  const times = [0, 0.1, 0.2, 0.3, 10];
  const lines = ['time,q1,q2,q3,q4,q5,q6,q7', ...times.map((t, k) => [t, 10 * k, 0, 0, -90, 0, 90, 0].join(','))];
  const file = join(scratch, 'timed_path.csv');
  writeFileSync(file, lines.join('\n') + '\n');
  const { page, errors } = await open(browser.context, writeView('timed_path', 'panda', '--path', file));
  assert.deepEqual(errors, []);
  const at = [0, 0.007, 0.009, 0.017, 0.025, 0.5, 0.79, 0.81, 0.99];
  const shown = await page.evaluate((fs) => fs.map((f) => window.dhikView.pathIndexAt(f)), at);
  assert.deepEqual(shown, [0, 0, 1, 2, 3, 3, 3, 4, 4]);
  await page.close();
});

test('--pose: the target is drawn and the IK solution reaches it', { timeout: 60000 }, async () => {
  const pose = [400, 200, 600, 0, 90, 0];
  const { page, errors } = await open(browser.context, writeView('pose', 'iiwa7', '--pose', ...pose.map(String)));
  assert.deepEqual(errors, []);
  assert.equal((await page.evaluate(() => window.dhikView.counts())).target, 1);
  const [solution] = await page.evaluate(() => window.dhikView.configurations());
  assert.equal(solution.label, 'IK (auto): converged');
  const tool = await page.evaluate(() => window.dhikView.toolPose());
  assert.ok(maxDifference(tool.slice(0, 3), pose.slice(0, 3)) <= 1e-3, `tool at ${tool}`); // 1e-6 m, in mm
  const reference = JSON.parse(run('fk', 'iiwa7', ...solution.q.map(String), '--json'));
  assert.ok(maxDifference(await page.evaluate(() => window.dhikView.tool()), reference.matrix.flat()) <= 1e-9);
  await page.close();
});

test('a robot named "</script>..." is shown by name and runs no script of its own', { timeout: 60000 }, async () => {
  const robot = data('view_hostile_name.yaml');
  const name = JSON.parse(run('show', robot, '--json')).robot;
  const { page, errors } = await open(browser.context, writeView('hostile', robot));
  assert.deepEqual(errors, []);
  assert.equal(await page.textContent('#panel h1'), name);
  assert.equal(await page.evaluate(() => window.pwned), undefined);
  assert.equal((await page.evaluate(() => window.dhikView.counts())).frame, 3);
  await page.close();
});

test('--all: as many configurations as dhik ik --all returns solutions, at the same q', { timeout: 60000 }, async () => {
  const pose = ['450', '200', '200', '0', '60', '-30'];
  const file = writeView('all', 'puma560', '--pose', ...pose, '--all');
  const all = JSON.parse(run('ik', 'puma560', '--pose', ...pose, '--all', '--json'));
  assert.equal(all.count, 8, 'a generic target of a spherical-wrist arm');
  const { page, errors } = await open(browser.context, file);
  assert.deepEqual(errors, []);
  const shown = await page.evaluate(() => window.dhikView.configurations());
  assert.equal(shown.length, 1 + all.solutions.length, "the default solver's solution, then every one of --all");
  all.solutions.forEach((s, k) => {
    const c = shown[k + 1];
    assert.match(c.label, new RegExp(`^solution ${k + 1} of 8, shoulder (left|right), elbow (up|down), wrist (flip|noflip)`));
    s.q.forEach((v, i) => assert.ok(Math.abs(c.q[i] - v) < 1e-9, `solution ${k + 1}, q${i + 1}: ${c.q[i]} vs ${v}`));
  });
  await page.close();
});
