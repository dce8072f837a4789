/**
 * DeepExpr's retrieval distance and score (seed 001): a human frame against a character's
 * expression database, by expression (Jensen–Shannon distance of network features) and geometry
 * (eq. 5 measurements relative to each face's own neutral). Pure: no DOM, no three.js.
 *
 * Port of recognition/retrieval/metrics.py (the reference; it explains each choice), pinned by
 * tests/vectors/retrieval.v1.json.
 */

import { CANONICAL_LABELS, canonicalName } from '../classify/canonicalLabels';

const EPS = 1e-12;
/** Below this a neutral measurement is treated as this (a closed mouth's height is ~0 px). */
const MIN_NEUTRAL = 1e-3;

/** A feature vector as a distribution: negatives clipped to 0, a tiny floor, sum 1. */
export function expressionDistribution(features: ArrayLike<number>): Float64Array {
  const p = new Float64Array(features.length);
  let sum = 0;
  for (let i = 0; i < p.length; i++) {
    p[i] = Math.max(0, features[i]) + EPS;
    sum += p[i];
  }
  for (let i = 0; i < p.length; i++) p[i] /= sum;
  return p;
}

/**
 * The app's expression posterior (a set's labels, or the network's) as a distribution over the
 * seven canonical expressions in CANONICAL_LABELS order: each label's mass goes to its canonical
 * name; labels that name none are left out and the rest renormalised. All zeros when no mass lands
 * on a canonical expression. Writes into `out` when given (the tracking worker's per-frame buffer).
 */
export function canonicalDistribution(labels: readonly string[], posterior: ArrayLike<number>, out = new Float64Array(CANONICAL_LABELS.length)): Float64Array {
  if (posterior.length !== labels.length) throw new Error(`${posterior.length} posterior values for ${labels.length} labels`);
  out.fill(0);
  let total = 0;
  for (let i = 0; i < labels.length; i++) {
    const c = canonicalName(labels[i]);
    const v = posterior[i];
    if (c === null || !(v > 0) || !Number.isFinite(v)) continue;
    out[CANONICAL_LABELS.indexOf(c)] += v;
    total += v;
  }
  if (total > 0) for (let k = 0; k < out.length; k++) out[k] /= total;
  return out;
}

/** Jensen–Shannon distance (base 2) between two distributions of the same length, in [0, 1]. */
export function jsDistance(p: ArrayLike<number>, q: ArrayLike<number>): number {
  if (p.length !== q.length) throw new Error(`distributions differ in length: ${p.length} and ${q.length}`);
  let div = 0;
  for (let i = 0; i < p.length; i++) {
    const m = 0.5 * (p[i] + q[i]);
    if (p[i] > 0) div += 0.5 * p[i] * Math.log2(p[i] / m);
    if (q[i] > 0) div += 0.5 * q[i] * Math.log2(q[i] / m);
  }
  return Math.sqrt(Math.max(0, div));
}

/** eq. 5 measurements relative to the same face's neutral ones: (x − n) / max(|n|, MIN_NEUTRAL). */
export function relativeGeometry(values: ArrayLike<number>, neutral: ArrayLike<number>): Float64Array {
  if (values.length !== neutral.length) throw new Error(`measurements and neutral differ in length: ${values.length} and ${neutral.length}`);
  const out = new Float64Array(values.length);
  for (let i = 0; i < out.length; i++) out[i] = (values[i] - neutral[i]) / Math.max(Math.abs(neutral[i]), MIN_NEUTRAL);
  return out;
}

/** A measurement the database never moves counts as varying by 1 % (not 0: no division by zero). */
export const MIN_GEOMETRY_SCALE = 1e-2;

/**
 * Per measurement, its standard deviation over the database's relative geometry, at least
 * MIN_GEOMETRY_SCALE: both sides are divided by it before comparing (a diagonal Mahalanobis
 * distance fitted on the database alone), so the lip heights do not drown the brows and lids.
 */
export function geometryScale(rows: readonly ArrayLike<number>[]): Float64Array {
  const m = rows[0]?.length ?? 0;
  const mean = new Float64Array(m);
  for (const r of rows) for (let k = 0; k < m; k++) mean[k] += r[k] / rows.length;
  const out = new Float64Array(m);
  for (const r of rows) for (let k = 0; k < m; k++) out[k] += (r[k] - mean[k]) ** 2 / rows.length;
  for (let k = 0; k < m; k++) out[k] = Math.max(Math.sqrt(out[k]), MIN_GEOMETRY_SCALE);
  return out;
}

/** Relative geometry in units of the database's spread (geometryScale). */
export function scaledGeometry(values: ArrayLike<number>, scale: ArrayLike<number>, out = new Float64Array(values.length)): Float64Array {
  for (let k = 0; k < values.length; k++) out[k] = values[k] / scale[k];
  return out;
}

/** RMS difference between a query's relative geometry and one database entry's. */
export function geometricDistance(query: ArrayLike<number>, entry: ArrayLike<number>): number {
  let s = 0;
  for (let i = 0; i < query.length; i++) {
    const d = entry[i] - query[i];
    s += d * d;
  }
  return Math.sqrt(s / query.length);
}

/**
 * φ for every database entry into `out`: α · JS distance + β · geometric distance ÷ its largest
 * over the database. α = 0: geometry only; β = 0: expression only.
 */
export function deepexprDistances(
  queryExpression: ArrayLike<number>,
  queryGeometry: ArrayLike<number>,
  databaseExpressions: readonly ArrayLike<number>[],
  databaseGeometry: readonly ArrayLike<number>[],
  alpha: number,
  beta: number,
  out: Float64Array = new Float64Array(alpha ? databaseExpressions.length : databaseGeometry.length),
): Float64Array {
  out.fill(0);
  if (beta) {
    let top = 0;
    for (let i = 0; i < out.length; i++) {
      out[i] = geometricDistance(queryGeometry, databaseGeometry[i]);
      top = Math.max(top, out[i]);
    }
    for (let i = 0; i < out.length; i++) out[i] = top > 0 ? (beta * out[i]) / top : 0;
  }
  if (alpha) for (let i = 0; i < out.length; i++) out[i] += alpha * jsDistance(queryExpression, databaseExpressions[i]);
  return out;
}

/** (Σ R_k − N_rel (N_rel + 1) / 2) ÷ (N · N_rel) over the relevant entries' ranks by distance; ties keep database order. */
export function normalisedRank(distances: ArrayLike<number>, relevant: readonly boolean[]): number {
  if (distances.length !== relevant.length) throw new Error(`${distances.length} distances but ${relevant.length} relevance flags`);
  const nRel = relevant.filter(Boolean).length;
  if (nRel === 0) throw new Error('no relevant entry: the score needs at least one (an expression the database lacks)');
  const order = Array.from({ length: distances.length }, (_, i) => i).sort((a, b) => distances[a] - distances[b] || a - b);
  let sum = 0;
  order.forEach((entry, rank) => {
    if (relevant[entry]) sum += rank + 1;
  });
  return (sum - (nRel * (nRel + 1)) / 2) / (distances.length * nRel);
}
