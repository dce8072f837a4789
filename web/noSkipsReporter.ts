/**
 * Vitest reporter: under `npm test` (MIMIC_NO_SKIPS=1) or CI=true a skipped test fails the run.
 * Tests skip themselves (describe.skipIf / it.skipIf) when a file setup writes is missing, such as
 * the canonical mesh or the exported face model; there that means setup did not do its job. Without
 * the variable the skipped tests are listed with their names (which say what they wait for) and the
 * run keeps its status. Same policy and wording as e2e/noSkipReporter.ts and tests/skip_policy.py.
 */
import path from 'node:path';
import type { Reporter, TestModule, Vitest } from 'vitest/node';
import { skipSummary, skipsFail } from '../e2e/noSkipReporter.js';

export default class NoSkipsReporter implements Reporter {
  private vitest?: Vitest;

  onInit(vitest: Vitest): void {
    this.vitest = vitest;
  }

  onTestRunEnd(testModules: ReadonlyArray<TestModule>): void {
    const root = this.vitest?.config.root ?? process.cwd();
    const skipped: string[] = [];
    for (const module of testModules) {
      for (const test of module.children.allTests()) {
        const result = test.result();
        if (result.state !== 'skipped') continue;
        const note = result.note ? `: ${result.note}` : test.options.mode === 'todo' ? ': todo' : '';
        skipped.push(`${path.relative(root, module.moduleId)} > ${test.fullName}${note}`);
      }
    }
    if (skipped.length === 0) return;
    // A -t name filter skips every other test on purpose: report them, never fail for them.
    const enforce = skipsFail() && !this.vitest?.config.testNamePattern;
    process.stderr.write(skipSummary(skipped, enforce));
    if (enforce) process.exitCode = 1;
  }
}
