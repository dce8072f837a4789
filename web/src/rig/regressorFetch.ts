/**
 * Fetch a character's rig regressor (seed 002) from where the app serves it — setup copies
 * models/rigs/ (written by `npm run rig:train`) to /models/rigs/. Optional: a character without one
 * is retargeted by retrieval, and the status says so.
 */
import { checkRegressorMeta, parseRegressor, type RigRegressor } from './regressor';

export function regressorUrls(baseUrl: string, character: string): { meta: string; binary: string } {
  const root = `${baseUrl.replace(/\/?$/, '/')}models/rigs/`;
  return { meta: `${root}${character}.regressor.json`, binary: `${root}${character}.regressor.bin` };
}

/**
 * The regressor, checked against the rig's controls and the pack in use (`packSha256`, its
 * binary's); null when the app ships none for this character. Throws an Error saying what to do
 * when one exists but cannot be used.
 */
export async function fetchRigRegressor(baseUrl: string, character: string, controlNames: readonly string[] | undefined, packSha256: string | undefined): Promise<RigRegressor | null> {
  const urls = regressorUrls(baseUrl, character);
  const get = async (url: string) => {
    try {
      return await fetch(url, { cache: 'no-cache' });
    } catch (err) {
      throw new Error(`${character}'s rig regressor could not be fetched from ${url} (${err instanceof Error ? err.message : String(err)}); is the Mimic server running?`);
    }
  };
  const metaRes = await get(urls.meta);
  if (metaRes.status === 404) return null;
  if (!metaRes.ok) throw new Error(`${character}'s rig regressor could not be fetched from ${urls.meta}: ${metaRes.status} ${metaRes.statusText}`);
  let json: unknown;
  try {
    json = await metaRes.json();
  } catch {
    throw new Error(`${urls.meta} is not JSON (a partial copy?): run npm run setup again`);
  }
  const meta = checkRegressorMeta(json, controlNames);
  const binRes = await get(urls.binary);
  if (!binRes.ok) throw new Error(`${character}'s rig regressor weights could not be fetched from ${urls.binary}: ${binRes.status}; run npm run setup again`);
  return parseRegressor(meta, await binRes.arrayBuffer(), packSha256);
}
