// `dhik view` in headless Chromium: the page loads from file:// with no console error and no
// network, draws one frame per D-H frame and one link and joint per row, is not blank, and its
// own forward kinematics (moved through the slider API) equals `dhik fk --frames` to 1e-9.
// Run: node --test tests/browser/view.test.mjs (DHIK=path/to/dhik; DHIK_SCREENSHOT=file.png saves
// the README's screenshot).
import assert from 'node:assert/strict';
import { writeFileSync } from 'node:fs';
import { test } from 'node:test';
import { fileURLToPath } from 'node:url';
import { comparePixels, open, run, useBrowser, writeView } from './support.mjs';

const data = (name) => fileURLToPath(new URL(`../data/${name}`, import.meta.url));
const BACKGROUND = [0xf4, 0xf5, 0xf7]; // web/src/scene.js
// Standard and modified D-H, prismatic and continuous joints, base and tool, mm/deg and m/rad.
const ROBOTS = ['puma560', 'panda', 'scara', 'stanford', 'ur5', data('view_base_tool.yaml')];

const browser = useBrowser();

/// Joint values spread over each joint's range (the limits, or +-180 deg for a continuous joint).
function spread(show) {
  const fractions = [0.31, 0.62, 0.17, 0.83, 0.45, 0.71, 0.28, 0.9];
  const half = show.units.angle === 'deg' ? 180 : Math.PI;
  return show.joints.map((j, i) => {
    const [lo, hi] = j.limits ?? [-half, half];
    return lo + (hi - lo) * fractions[i % fractions.length];
  });
}

const maxDifference = (a, b) => Math.max(...a.map((v, k) => Math.abs(v - b[k])));
const flat = (rows) => rows.flat();

for (const robot of ROBOTS) {
  const name = robot.split('/').pop().replace('.yaml', '');
  test(`${name}: loads from file:// cleanly, counts match the robot, FK equals dhik fk to 1e-9`, { timeout: 60000 }, async () => {
    const show = JSON.parse(run('show', robot, '--json'));
    const n = show.dof;
    const { page, errors, requests } = await open(browser.context, writeView(name, robot));
    assert.deepEqual(errors, [], 'console errors');
    assert.deepEqual(requests.filter((u) => !u.startsWith('file:') && !u.startsWith('data:')), [], 'network requests');

    const counts = await page.evaluate(() => window.dhikView.counts());
    assert.equal(counts.frame, n + 1, 'D-H frames 0..n');
    assert.equal(counts.link, n, 'links');
    assert.equal(counts.joint, n, 'joints');
    assert.equal(counts['joint-axis'], n, 'joint axes');
    assert.equal(counts.base, 1);
    assert.equal(counts.tool, 1);
    assert.equal(counts.target, undefined);
    assert.equal(counts.label, 3 * (n + 1) + 3 + n, 'x, y, z of every frame and the tool, and J1..Jn');

    // One slider per joint, spanning the limits (continuous joints: +-180 deg).
    const ranges = await page.$$eval('#joints input[type=range]', (inputs) => inputs.map((i) => [Number(i.min), Number(i.max)]));
    const half = show.units.angle === 'deg' ? 180 : Math.PI;
    // The page divides the SI limits by the unit; show says them as written (-3.9992, not -3.9991999999999996).
    const limits = show.joints.map((j) => j.limits ?? [-half, half]);
    assert.equal(ranges.length, limits.length);
    ranges.forEach((range, k) => range.forEach((v, e) => {
      assert.ok(Math.abs(v - limits[k][e]) <= 1e-12 * Math.max(1, Math.abs(v)), `joint ${k + 1}: ${v} vs ${limits[k][e]}`);
    }));

    const q = spread(show);
    const tool = await page.evaluate((values) => window.dhikView.setJointValues(values), q);
    const reference = JSON.parse(run('fk', robot, ...q.map(String), '--frames', '--json'));
    const frames = await page.evaluate(() => window.dhikView.frames());
    const drawn = await page.evaluate(() => window.dhikView.drawnFrames());
    assert.equal(frames.length, n + 1);
    assert.equal(reference.frames.length, n + 1);
    for (let i = 0; i <= n; ++i) {
      const want = flat(reference.frames[i].matrix);
      assert.ok(maxDifference(frames[i], want) <= 1e-9, `frame ${i}: page ${frames[i]} dhik ${want}`);
      assert.ok(maxDifference(drawn[i], want) <= 1e-9, `frame ${i} as drawn: ${drawn[i]}`);
    }
    const toolMatrix = await page.evaluate(() => window.dhikView.tool());
    assert.ok(maxDifference(toolMatrix, flat(reference.matrix)) <= 1e-9, 'tool');
    assert.ok(maxDifference(drawn[n + 1], flat(reference.matrix)) <= 1e-9, 'tool as drawn');
    assert.ok(maxDifference(tool.slice(0, 3), reference.position) <= 1e-9, 'tool position');
    assert.ok(maxDifference(tool.slice(3), reference.abc) <= 1e-9, 'tool A B C');
    const readout = await page.textContent('#readout');
    const digits = show.units.length === 'mm' ? 3 : 6;
    const shown = reference.position.map((v) => (Math.abs(v) < 0.5 * 10 ** -digits ? 0 : v).toFixed(digits));
    assert.ok(readout.includes(`xyz  ${shown.join(' ')} ${show.units.length}`), readout);
    await page.close();
  });
}

test('a slider moves the arm: its input event sets q, the FK and the pixels change', { timeout: 60000 }, async () => {
  const { page, errors } = await open(browser.context, writeView('slider', 'ur5', '--q', '0', '-90', '0', '-90', '0', '0'));
  const canvas = page.locator('#view canvas');
  const before = await canvas.screenshot();
  const stats = await comparePixels(page, before, { background: BACKGROUND });
  assert.ok(stats.nonBackground > 0.01 * stats.total, `canvas nearly blank: ${stats.nonBackground} of ${stats.total} pixels drawn`);
  await page.$eval('#q2', (input) => {
    input.value = '-30';
    input.dispatchEvent(new Event('input'));
  });
  const q = await page.evaluate(() => window.dhikView.jointValues());
  assert.deepEqual(q, [0, -30, 0, -90, 0, 0]);
  const reference = JSON.parse(run('fk', 'ur5', ...q.map(String), '--json'));
  const tool = await page.evaluate(() => window.dhikView.tool());
  assert.ok(maxDifference(tool, flat(reference.matrix)) <= 1e-9);
  const { changed } = await comparePixels(page, before, { background: BACKGROUND, other: await canvas.screenshot() });
  assert.ok(changed > 1000, `only ${changed} pixels changed when joint 2 moved by 60 deg`);
  assert.deepEqual(errors, []);
  await page.close();
});

test('the README screenshot: panda with a target and its IK solution', { timeout: 60000 }, async () => {
  const file = writeView('readme', 'panda', '--q', '20', '-20', '0', '-110', '0', '95', '45', '--pose', '450', '200', '350', '180', '0', '180');
  const { page, errors } = await open(browser.context, file);
  assert.deepEqual(errors, []);
  const counts = await page.evaluate(() => window.dhikView.counts());
  assert.equal(counts.target, 1);
  await page.locator('#configurations button').nth(1).click(); // the IK solution, at the target
  const png = await page.screenshot();
  const stats = await comparePixels(page, await page.locator('#view canvas').screenshot(), { background: BACKGROUND });
  assert.ok(stats.nonBackground > 0.01 * stats.total, `canvas nearly blank: ${stats.nonBackground} of ${stats.total}`);
  if (process.env.DHIK_SCREENSHOT) writeFileSync(process.env.DHIK_SCREENSHOT, png);
  await page.close();
});
