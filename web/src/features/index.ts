/**
 * Features for the custom-expression recogniser — port of the Python reference
 * `recognition.features` (same names, camelCase). Pure: cutting the crop from a frame (canvas,
 * VideoFrame) is inference/crop.ts.
 */
export * from './appearance';
export * from './extract';
export * from './geometry';
export * from './landmarks';
export * from './normalize';
export * from './schema';
export * from './selection';
export * from './needs';
