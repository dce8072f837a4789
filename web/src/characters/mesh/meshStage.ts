/**
 * The DOM + three.js plumbing both mesh characters share: a wrapper div carrying the semantic
 * data-* attributes, a transparent WebGL canvas, a camera and a key/fill light rig, and the
 * "no WebGL" fallback message.
 */
import {
  AmbientLight,
  DirectionalLight,
  HemisphereLight,
  PerspectiveCamera,
  Scene,
  WebGLRenderer,
} from 'three';

/** Shown instead of the canvas when no WebGL2 context can be created. */
export const WEBGL_UNAVAILABLE_MESSAGE =
  '3D view needs WebGL, which this browser has turned off or does not support. Enable hardware acceleration (or WebGL) in the browser settings, or pick a cutout character.';

export type WebGlState = 'ok' | 'unavailable';

/** Default size when the container has not been laid out yet (0×0 would make a degenerate camera). */
const FALLBACK_SIZE = 300;

export interface StageOptions {
  readonly characterId: string;
  /** World-space half extents that must stay in view (the camera backs off to fit both). */
  readonly halfHeight: number;
  readonly halfWidth: number;
  readonly fovDeg?: number;
}

/**
 * Camera distance at which a view of `fovDeg` vertical field of view and `aspect` (w/h) shows at
 * least ±halfWidth × ±halfHeight at z = 0.
 */
export function fitCameraDistance(aspect: number, halfHeight: number, halfWidth: number, fovDeg: number): number {
  const tanHalf = Math.tan((fovDeg * Math.PI) / 360);
  const a = Number.isFinite(aspect) && aspect > 0 ? aspect : 1;
  return Math.max(halfHeight / tanHalf, halfWidth / (tanHalf * a));
}

let softwareCache: boolean | null = null;

/**
 * True when WebGL is a CPU rasteriser (SwiftShader, llvmpipe): then every pixel costs CPU time that
 * the face tracker needs, so the stage renders without multisampling and at a reduced pixel ratio.
 */
function softwareRenderer(doc: Document): boolean {
  // The probe costs a whole WebGL context; the answer holds for the page's life.
  softwareCache ??= probeSoftwareRenderer(doc);
  return softwareCache;
}

function probeSoftwareRenderer(doc: Document): boolean {
  try {
    const probe = doc.createElement('canvas');
    const gl = probe.getContext('webgl2');
    if (!gl) return false;
    const info = gl.getExtension('WEBGL_debug_renderer_info');
    const name = String(gl.getParameter(info ? info.UNMASKED_RENDERER_WEBGL : gl.RENDERER));
    gl.getExtension('WEBGL_lose_context')?.loseContext();
    return /swiftshader|llvmpipe|software/i.test(name);
  } catch {
    return false;
  }
}

function webgl2Available(canvas: HTMLCanvasElement, antialias: boolean): boolean {
  try {
    // Probing first keeps three.js from logging a console error on machines without WebGL; three
    // then reuses this context, since getContext returns the same one for the same canvas.
    return !!canvas.getContext('webgl2', { alpha: true, antialias });
  } catch {
    return false;
  }
}

/**
 * The stage's lights (also the expression database's, so its renders look like the live character).
 * Warm key from upper screen-right, cool dim fill from the left, soft sky/ground bounce: reads as a
 * lit 3D form on any page background, including the transparent canvas over the app UI.
 */
export function addStageLights(scene: Scene): void {
  const key = new DirectionalLight(0xfff1e0, 2.4);
  key.position.set(2.5, 3, 4);
  const fill = new DirectionalLight(0xdde8ff, 0.9);
  fill.position.set(-3.5, 0.5, 2);
  const rim = new DirectionalLight(0xffffff, 0.6);
  rim.position.set(0, 2, -4);
  scene.add(key, fill, rim, new HemisphereLight(0xffffff, 0x8a7a70, 0.6), new AmbientLight(0xffffff, 0.15));
}

/** One mounted stage. `renderer` is null when WebGL is unavailable. */
export class MeshStage {
  readonly root: HTMLDivElement;
  readonly scene = new Scene();
  readonly camera: PerspectiveCamera;
  readonly renderer: WebGLRenderer | null;
  readonly webgl: WebGlState;
  private readonly options: StageOptions;
  private readonly attrCache = new Map<string, string>();
  private readonly numberCache = new Map<string, number>();

  constructor(container: HTMLElement, options: StageOptions) {
    this.options = options;
    const doc = container.ownerDocument;
    this.root = doc.createElement('div');
    this.root.dataset.testid = 'mesh-character';
    this.root.dataset.character = options.characterId;
    this.root.style.cssText = 'position:relative;width:100%;height:100%;overflow:hidden';
    const canvas = doc.createElement('canvas');
    canvas.style.cssText = 'display:block;width:100%;height:100%';
    this.camera = new PerspectiveCamera(options.fovDeg ?? 30, 1, 0.1, 50);

    let renderer: WebGLRenderer | null = null;
    const software = softwareRenderer(doc);
    if (webgl2Available(canvas, !software)) {
      try {
        renderer = new WebGLRenderer({ canvas, alpha: true, antialias: !software });
      } catch {
        renderer = null;
      }
    }
    this.renderer = renderer;
    this.webgl = renderer ? 'ok' : 'unavailable';
    if (renderer) {
      renderer.setClearColor(0x000000, 0);
      const dpr = doc.defaultView?.devicePixelRatio ?? 1;
      renderer.setPixelRatio(software ? Math.min(dpr, 1) * 0.75 : Math.min(dpr, 2));
      this.root.dataset.renderer = software ? 'software' : 'hardware';
      this.root.appendChild(canvas);
      this.addLights();
    } else {
      const message = doc.createElement('p');
      message.dataset.testid = 'mesh-webgl-unavailable';
      message.setAttribute('role', 'status');
      message.textContent = WEBGL_UNAVAILABLE_MESSAGE;
      message.style.cssText = 'margin:0;padding:1em;text-align:center;font:inherit;opacity:0.8';
      this.root.appendChild(message);
    }
    this.setAttr('webgl', this.webgl);
    container.appendChild(this.root);
    this.resize(container.clientWidth || FALLBACK_SIZE, container.clientHeight || FALLBACK_SIZE);
  }

  private addLights(): void {
    addStageLights(this.scene);
  }

  /** Update renderer and camera for a new container size in CSS pixels. */
  resize(widthPx: number, heightPx: number): void {
    const w = Math.max(1, Math.round(widthPx));
    const h = Math.max(1, Math.round(heightPx));
    this.camera.aspect = w / h;
    this.camera.position.set(0, 0, fitCameraDistance(w / h, this.options.halfHeight, this.options.halfWidth, this.camera.fov));
    this.camera.lookAt(0, 0, 0);
    this.camera.updateProjectionMatrix();
    // CSS keeps the canvas at 100 % of the wrapper; only the drawing buffer follows the size.
    this.renderer?.setSize(w, h, false);
  }

  /** Write a data-* attribute only when its text changed: DOM writes per frame are not free. */
  setAttr(name: string, value: string): void {
    if (this.attrCache.get(name) === value) return;
    this.attrCache.set(name, value);
    this.root.setAttribute(`data-${name}`, value);
  }

  /** Write a number with two decimals; formats only when the rounded value changed (no per-frame strings). */
  setNumberAttr(name: string, value: number): void {
    const q = Number.isFinite(value) ? Math.round(value * 100) : 0;
    if (this.numberCache.get(name) === q) return;
    this.numberCache.set(name, q);
    this.setAttr(name, (q / 100).toFixed(2));
  }

  /** Show a problem (e.g. the mesh asset failed to load) over the canvas. */
  showError(text: string): void {
    const message = this.root.ownerDocument.createElement('p');
    message.dataset.testid = 'mesh-error';
    message.setAttribute('role', 'alert');
    message.textContent = text;
    message.style.cssText = 'position:absolute;inset:auto 0 0 0;margin:0;padding:0.5em;text-align:center;font:inherit;font-size:0.85em';
    this.root.appendChild(message);
  }

  draw(): void {
    this.renderer?.render(this.scene, this.camera);
  }

  /**
   * Compile the scene's shaders ahead of the first draw (which would otherwise compile them in its
   * own task); where the browser compiles in parallel (KHR_parallel_shader_compile) the page keeps
   * running meanwhile. Resolves at once without WebGL.
   */
  async compile(): Promise<void> {
    if (this.renderer) await this.renderer.compileAsync(this.scene, this.camera);
  }

  dispose(): void {
    if (this.renderer) {
      this.renderer.dispose();
      // Releases the context now rather than at GC: browsers cap live WebGL contexts (~16).
      this.renderer.forceContextLoss();
    }
    this.root.remove();
  }
}

/** Hand the thread back for one task (input, rendering and timers run in between). */
export function nextTask(): Promise<void> {
  const s = (globalThis as { scheduler?: { yield?: () => Promise<void> } }).scheduler;
  if (s?.yield) return s.yield();
  return new Promise((resolve) => setTimeout(resolve, 0));
}

/** A number rounded to two decimals, as the data-* attributes show it. */
export function round2(value: number): number {
  return Number.isFinite(value) ? Math.round(value * 100) / 100 : 0;
}
