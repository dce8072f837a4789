/** A hand-made 2-feature model (neutral + "a") shared by the classify unit tests. */
export function tinyModelJson(): Record<string, unknown> {
  return {
    format: 'mimic.expression-model',
    version: 1,
    labels: ['neutral', 'a'],
    featureSchema: 7,
    featureCount: 2,
    standardisation: { mean: [0, 0], std: [1, 1] },
    ensembles: {
      neutral: { svms: [{ w: [-1, 0], b: 0 }], weights: [1] },
      a: { svms: [{ w: [1, 0], b: 0 }, { w: [0, 1], b: 0 }], weights: [0.5, 0.5] },
    },
    hmm: {
      params: { neutralStay: 0.9, neutralLeave: 0.1, expressionStay: 1, expressionSwitch: 0 },
      thresholds: { a: 0.5 },
      temperature: 1,
    },
    beta: 0.01,
    trainedWith: {},
  };
}
