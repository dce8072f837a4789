/** The tests' one seeded random source (a 32-bit LCG): the same numbers on every machine and run. */
export function seededRandom(seed: number): () => number {
  let s = seed >>> 0;
  return () => (s = (s * 1664525 + 1013904223) >>> 0) / 2 ** 32;
}
