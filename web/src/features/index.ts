/**
 * Features for the custom-expression recogniser — port of the Python reference
 * `recognition.features` (same names, camelCase). Pure except crop.ts (canvas), which is not
 * re-exported here so that importing this module never touches canvas APIs.
 */
export * from './appearance';
export * from './extract';
export * from './geometry';
export * from './landmarks';
export * from './normalize';
export * from './schema';
export * from './selection';
export * from './needs';
