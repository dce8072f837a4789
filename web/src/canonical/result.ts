/** One frame of the canonical recogniser (seed 000's CNN path), as its worker sends it and FrameResult carries it. */
export interface CanonicalResult {
  /** CANONICAL_LABELS: neutral first. */
  readonly labels: readonly string[];
  /** The network's probabilities for this frame. */
  readonly probabilities: Float32Array;
  /** HMM-smoothed posterior. */
  readonly posterior: Float64Array;
  /** The smoothed, thresholded label. */
  readonly label: string;
}
