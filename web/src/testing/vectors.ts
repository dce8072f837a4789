/** Comparing a port's numbers with a shared vectors file: |actual − expected| ≤ abs + rel·|expected|, with the way to regenerate in the message. */
import { expect } from 'vitest';

export function expectClose(actual: ArrayLike<number>, expected: readonly number[], tolerance: { abs: number; rel: number }, where: string, regenerate: string): void {
  const { abs, rel } = tolerance;
  expect(actual.length, `${where}: length; ${regenerate}`).toBe(expected.length);
  for (let i = 0; i < expected.length; i++) {
    if (!(Math.abs(actual[i] - expected[i]) <= abs + rel * Math.abs(expected[i]))) {
      expect.fail(`${where}[${i}]: got ${actual[i]}, expected ${expected[i]} (tolerance abs ${abs} rel ${rel}); ${regenerate}`);
    }
  }
}
