/**
 * Playwright reporter: under `npm test` a skipped test fails the run.
 *
 * A spec skips when something it needs is missing (the browser, a model file setup writes). Under
 * `npm test` (MIMIC_NO_SKIPS=1) or in CI (CI=true) that means the setup did not do its job, so the
 * run's status becomes "failed" and the skipped tests are listed with their reasons. Without the
 * variable the list is printed and the run keeps its status. The policy and the list's wording are
 * shared with vitest's reporter (web/noSkipsReporter.ts) and pytest's (tests/skip_policy.py).
 */
import type { FullResult, Reporter, Suite, TestCase } from '@playwright/test/reporter';

export const NO_SKIPS_ENV = 'MIMIC_NO_SKIPS';

/** True when a skip must fail the run: MIMIC_NO_SKIPS set (not empty or 0), or CI=true (or 1). */
export function skipsFail(env: Record<string, string | undefined> = process.env): boolean {
  const flag = (env[NO_SKIPS_ENV] ?? '').trim();
  const ci = (env.CI ?? '').trim().toLowerCase();
  return (flag !== '' && flag !== '0') || ci === 'true' || ci === '1';
}

/** The summary printed after a run that skipped tests (one "SKIPPED name: reason" line each). */
export function skipSummary(skipped: readonly string[], enforce: boolean): string {
  const title = enforce
    ? `${skipped.length} skipped: a skip fails this run (${NO_SKIPS_ENV}=1 or CI=true)`
    : `${skipped.length} skipped (under npm test, ${NO_SKIPS_ENV}=1 or CI=true, they would fail the run)`;
  return `\n${title}\n${skipped.map((s) => `SKIPPED ${s}`).join('\n')}\n`;
}

function describe(test: TestCase): string {
  const [, project, file, ...titles] = test.titlePath();
  const why = test.annotations
    .filter((a) => a.type === 'skip' || a.type === 'fixme')
    .map((a) => a.description ?? a.type)
    .join('; ');
  return `${project ? `[${project}] ` : ''}${[file, ...titles].join(' › ')}: ${why || 'no reason given'}`;
}

export default class NoSkipReporter implements Reporter {
  private root?: Suite;

  onBegin(_config: unknown, suite: Suite): void {
    this.root = suite;
  }

  printsToStdio(): boolean {
    return false; // the list reporter still prints the run; this one adds its summary only
  }

  async onEnd(result: FullResult): Promise<{ status: FullResult['status'] } | undefined> {
    const skipped = (this.root?.allTests() ?? []).filter((t) => t.outcome() === 'skipped').map(describe);
    if (skipped.length === 0) return undefined;
    const enforce = skipsFail();
    process.stderr.write(skipSummary(skipped, enforce));
    return enforce && result.status === 'passed' ? { status: 'failed' } : undefined;
  }
}
