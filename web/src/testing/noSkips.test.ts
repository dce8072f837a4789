// The skip policy's reporters (web/noSkipsReporter.ts for vitest, e2e/noSkipReporter.ts for
// Playwright): an inner run with a skipping test must fail under MIMIC_NO_SKIPS=1 or CI=true and
// name the test and why, and pass (still naming it) without.
import { spawnSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { afterAll, describe, expect, it } from 'vitest';
import { skipsFail } from '../../../e2e/noSkipReporter';

const ROOT = path.resolve(import.meta.dirname, '../../..');
// Inside the checkout (ignored), so the inner runs resolve vitest and Playwright from its node_modules.
const WORK = fs.mkdtempSync(path.join(ROOT, '.cache', 'no-skips-'));
afterAll(() => fs.rmSync(WORK, { recursive: true, force: true }));

function run(dir: string, cli: string[], env: Record<string, string>) {
  const clean = Object.fromEntries(Object.entries(process.env).filter(([k]) => k !== 'CI' && !k.startsWith('MIMIC_') && !k.startsWith('VITEST')));
  const r = spawnSync(process.execPath, cli, { cwd: dir, env: { ...clean, FORCE_COLOR: '0', ...env }, encoding: 'utf8', timeout: 90_000 });
  return { status: r.status, out: `${r.stdout}\n${r.stderr}` };
}

describe('vitest: NoSkipsReporter', () => {
  const dir = path.join(WORK, 'vitest');
  fs.mkdirSync(dir, { recursive: true });
  fs.writeFileSync(path.join(dir, 'vitest.config.ts'), [
    `import NoSkipsReporter from ${JSON.stringify(path.join(ROOT, 'web', 'noSkipsReporter.ts'))};`,
    `export default { test: { include: ['*.test.ts'], reporters: ['default', new NoSkipsReporter()] } };`,
  ].join('\n'));
  const spec = (skipping: boolean) => fs.writeFileSync(path.join(dir, 'a.test.ts'), [
    `import { describe, it, expect } from 'vitest';`,
    `it('runs', () => expect(1).toBe(1));`,
    skipping ? `describe.skipIf(true)('needs the canonical mesh (skipped until setup)', () => { it('reads it', () => {}); });` : '',
    skipping ? `it('skips itself', (ctx) => ctx.skip('model.bin is absent'));` : '',
  ].join('\n'));
  const vitest = (env: Record<string, string>) =>
    run(dir, [path.join(ROOT, 'node_modules', 'vitest', 'vitest.mjs'), 'run', '--config', 'vitest.config.ts'], env);

  it('fails a run that skipped, naming each test and why, and passes it without the variable', () => {
    spec(true);
    for (const env of [{ MIMIC_NO_SKIPS: '1' }, { CI: 'true' }] as Record<string, string>[]) {
      const r = vitest(env);
      expect(r.status, r.out).toBe(1);
      expect(r.out).toContain('2 skipped: a skip fails this run');
      expect(r.out).toContain('a.test.ts > needs the canonical mesh (skipped until setup) > reads it');
      expect(r.out).toContain('a.test.ts > skips itself: model.bin is absent');
    }
    const r = vitest({});
    expect(r.status, r.out).toBe(0);
    expect(r.out).toContain('2 skipped (under npm test');
  }, 180_000);

  it('passes a run without skips under the variable', () => {
    spec(false);
    const r = vitest({ MIMIC_NO_SKIPS: '1' });
    expect(r.status, r.out).toBe(0);
    expect(r.out).not.toContain('SKIPPED');
  }, 90_000);
});

describe('playwright: NoSkipReporter', () => {
  const dir = path.join(WORK, 'playwright');
  fs.mkdirSync(dir, { recursive: true });
  fs.writeFileSync(path.join(dir, 'pw.config.ts'), [
    `import { defineConfig } from '@playwright/test';`,
    // outputDir named: left to itself Playwright writes .last-run.json into the checkout's root.
    `export default defineConfig({ testDir: '.', outputDir: ${JSON.stringify(path.join(dir, 'results'))}, workers: 1,`,
    `  reporter: [['list'], [${JSON.stringify(path.join(ROOT, 'e2e', 'noSkipReporter.ts'))}]] });`,
  ].join('\n'));
  fs.writeFileSync(path.join(dir, 'a.spec.ts'), [
    `import { test, expect } from '@playwright/test';`,
    `test('runs', () => expect(1).toBe(1));`, // no page fixture: no browser is started
    `test('needs chromium', () => { test.skip(process.env.SKIP_IT === '1', '/usr/bin/chromium is missing'); });`,
  ].join('\n'));
  const playwright = (env: Record<string, string>) =>
    run(dir, [path.join(ROOT, 'node_modules', '@playwright', 'test', 'cli.js'), 'test', '--config', 'pw.config.ts'], env);

  it('fails a run that skipped, naming the test and why, and passes it without the variable', () => {
    const r = playwright({ SKIP_IT: '1', MIMIC_NO_SKIPS: '1' });
    expect(r.status, r.out).toBe(1);
    expect(r.out).toContain('1 skipped: a skip fails this run');
    expect(r.out).toContain('a.spec.ts › needs chromium: /usr/bin/chromium is missing');
    const quiet = playwright({ SKIP_IT: '1' });
    expect(quiet.status, quiet.out).toBe(0);
    expect(quiet.out).toContain('1 skipped (under npm test');
    const none = playwright({ MIMIC_NO_SKIPS: '1' });
    expect(none.status, none.out).toBe(0);
    expect(none.out).not.toContain('SKIPPED');
  }, 240_000);
});

describe('skipsFail', () => {
  it.each([
    [{}, false], [{ MIMIC_NO_SKIPS: '1' }, true], [{ MIMIC_NO_SKIPS: '0' }, false], [{ MIMIC_NO_SKIPS: '' }, false],
    [{ CI: 'true' }, true], [{ CI: 'TRUE' }, true], [{ CI: '1' }, true], [{ CI: 'false' }, false],
  ])('%o -> %s', (env, expected) => expect(skipsFail(env)).toBe(expected));
});
