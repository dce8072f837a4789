/**
 * MediaPipe's canonical face mesh (468 vertices, 898 triangles), as written by setup from the
 * landmarker bundle's geometry metadata. It is fetched at runtime rather than bundled because it is
 * a generated, git-ignored asset whose licence and version follow the landmarker bundle.
 */

/** Where the app serves the mesh (public/models/canonical_face_mesh.json). */
export const CANONICAL_MESH_URL = `${import.meta.env?.BASE_URL ?? '/'}models/canonical_face_mesh.json`;
export const CANONICAL_MESH_FORMAT = 'mimic.canonical-face-mesh';
export const CANONICAL_MESH_VERSION = 1;
/** The face mesh has 468 vertices; the landmarker's extra 10 (irises) are not part of the topology. */
export const CANONICAL_VERTEX_COUNT = 468;
export const CANONICAL_TRIANGLE_COUNT = 898;

/** The validated mesh, in typed arrays ready for GPU buffers. */
export interface CanonicalFaceMesh {
  readonly vertexCount: number;
  readonly triangleCount: number;
  /** x, y, z per vertex in centimetres; y up, z towards the viewer, the subject's right eye at -x. */
  readonly positionsCm: Float32Array;
  readonly uvs: Float32Array;
  /** Three vertex indices per triangle, counter-clockwise seen from the front. */
  readonly triangles: Uint16Array;
}

function numberArray(json: Record<string, unknown>, key: string, expectedLength: number, source: string): number[] {
  const value = json[key];
  if (!Array.isArray(value)) throw new Error(`Canonical face mesh ${source}: "${key}" must be an array`);
  if (value.length !== expectedLength) {
    throw new Error(`Canonical face mesh ${source}: "${key}" has ${value.length} numbers, expected ${expectedLength}`);
  }
  for (let i = 0; i < value.length; i++) {
    if (typeof value[i] !== 'number' || !Number.isFinite(value[i])) {
      throw new Error(`Canonical face mesh ${source}: "${key}"[${i}] is not a finite number`);
    }
  }
  return value as number[];
}

/**
 * Validate parsed JSON and convert it to typed arrays. Throws an Error naming the first problem
 * (wrong format, version, counts, array lengths or out-of-range indices): a silently wrong mesh
 * would render as garbage that is much harder to trace back to a stale setup.
 */
export function parseCanonicalFaceMesh(json: unknown, source = CANONICAL_MESH_URL): CanonicalFaceMesh {
  if (typeof json !== 'object' || json === null || Array.isArray(json)) {
    throw new Error(`Canonical face mesh ${source}: expected a JSON object`);
  }
  const obj = json as Record<string, unknown>;
  if (obj.format !== CANONICAL_MESH_FORMAT) {
    throw new Error(`Canonical face mesh ${source}: format is ${JSON.stringify(obj.format)}, expected "${CANONICAL_MESH_FORMAT}" (re-run setup)`);
  }
  if (obj.version !== CANONICAL_MESH_VERSION) {
    throw new Error(`Canonical face mesh ${source}: version is ${JSON.stringify(obj.version)}, expected ${CANONICAL_MESH_VERSION} (re-run setup)`);
  }
  if (obj.vertexCount !== CANONICAL_VERTEX_COUNT) {
    throw new Error(`Canonical face mesh ${source}: vertexCount is ${JSON.stringify(obj.vertexCount)}, expected ${CANONICAL_VERTEX_COUNT}`);
  }
  if (obj.triangleCount !== CANONICAL_TRIANGLE_COUNT) {
    throw new Error(`Canonical face mesh ${source}: triangleCount is ${JSON.stringify(obj.triangleCount)}, expected ${CANONICAL_TRIANGLE_COUNT}`);
  }
  const positions = numberArray(obj, 'positionsCm', CANONICAL_VERTEX_COUNT * 3, source);
  const uvs = numberArray(obj, 'uvs', CANONICAL_VERTEX_COUNT * 2, source);
  const triangles = numberArray(obj, 'triangles', CANONICAL_TRIANGLE_COUNT * 3, source);
  for (let i = 0; i < triangles.length; i++) {
    const t = triangles[i];
    if (!Number.isInteger(t) || t < 0 || t >= CANONICAL_VERTEX_COUNT) {
      throw new Error(`Canonical face mesh ${source}: triangles[${i}] = ${t} is not a vertex index`);
    }
  }
  return {
    vertexCount: CANONICAL_VERTEX_COUNT,
    triangleCount: CANONICAL_TRIANGLE_COUNT,
    positionsCm: Float32Array.from(positions),
    uvs: Float32Array.from(uvs),
    triangles: Uint16Array.from(triangles),
  };
}

/** The subset of fetch() the loader needs, so tests can pass a fake. */
export type FetchLike = (url: string) => Promise<{ ok: boolean; status: number; json(): Promise<unknown> }>;

let cached: Promise<CanonicalFaceMesh> | null = null;

/**
 * Fetch and validate the mesh. With the default URL and fetch the result is shared between
 * characters (it never changes while the page lives); a failure is not cached so a remount retries.
 */
export function loadCanonicalFaceMesh(url = CANONICAL_MESH_URL, fetchImpl?: FetchLike): Promise<CanonicalFaceMesh> {
  const shareable = url === CANONICAL_MESH_URL && fetchImpl === undefined;
  if (shareable && cached) return cached;
  const doFetch: FetchLike = fetchImpl ?? ((u) => fetch(u));
  const promise = (async () => {
    let response: Awaited<ReturnType<FetchLike>>;
    try {
      response = await doFetch(url);
    } catch (err) {
      throw new Error(`Canonical face mesh ${url}: could not be fetched (${err instanceof Error ? err.message : String(err)})`);
    }
    if (!response.ok) throw new Error(`Canonical face mesh ${url}: HTTP ${response.status} (has setup been run?)`);
    let json: unknown;
    try {
      json = await response.json();
    } catch {
      throw new Error(`Canonical face mesh ${url}: response is not valid JSON`);
    }
    return parseCanonicalFaceMesh(json, url);
  })();
  if (shareable) {
    cached = promise;
    promise.catch(() => {
      if (cached === promise) cached = null;
    });
  }
  return promise;
}
