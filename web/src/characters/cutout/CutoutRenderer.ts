/**
 * The DOM side of a cutout character: builds one <svg> with every piece of artwork at mount, then
 * per frame only rewrites transforms, toggles which pre-built artwork group is displayed, and
 * updates the semantic data-* attributes, each only when its value changed.
 *
 * Control mode (a renderer built with a CutoutControlRig, after setControls(values)): the face is
 * the neutral artwork deformed by the rig's controls, with no artwork swaps, while head pose, gaze
 * and the body still follow the RigFrame passed to render().
 */
import { SWAP_SLOTS, type CharacterDebugState, type CutoutCharacter, type RigFrame, type SwapSlot, type SwapState } from '../types';
import type { CutoutArt } from './art/types';
import { ArtworkRegistry, assertSwapSlot, type AnyArtworkDef } from './registry';
import {
  createAutoLatches, createResolvedSwaps, eyesLabel, resolveSwaps, updateLatches, type PoseParts,
} from './swapLogic';
import {
  clamp, computeTransforms, createMotionState, createTransformBuffer, lidClosure, mouthOpenScale, updateMotion, Xf,
} from './motion';
import { AttrWriter, numAttr, parseSvgFragment, SVG_NS, TransformWriter, VariantSwitch } from './svgDom';
import type { StylisedRig } from '../mesh/stylised/rig';
import { unit } from './continuous/affine';
import { createRigPartBuffer, isRigPartName, RigPart, type CutoutControlRig } from './continuous/controlRig';

/** A cutout that also accepts custom artwork at runtime (e.g. user-drawn expressions). */
export interface EditableCutoutCharacter extends CutoutCharacter {
  /**
   * Add artwork to `slot` (shown in `slots` at once, and built into the DOM if mounted). Pose
   * artwork may name `mouth`/`eyes`/`brows` part ids and set `replacesFace`; eye artwork may set
   * `blinks`. Throws on a duplicate or malformed id, unknown referenced parts, or invalid SVG.
   */
  addArtwork(slot: SwapSlot, def: AnyArtworkDef): void;
}

/** A cutout whose face can be driven by a continuous rig's control values instead of by swaps. */
export interface ControllableCutoutCharacter extends EditableCutoutCharacter {
  readonly controlRig: StylisedRig;
  /**
   * Drive the face by `values` (controlRig order, copied; clamped to [0, 1], NaN as 0) from the next
   * render() on, or hand it back to the swap-driven face with null. Pins stay stored and apply again
   * once control mode ends.
   */
  setControls(values: ArrayLike<number> | null): void;
}

/** The data-* labels control mode reports (the face is not a swap choice then). */
export const CONTROL_MODE_LABELS = { mouth: 'controls', eyes: 'open', brows: 'neutral', pose: 'controls' } as const;

interface PlainVariant { readonly el: Element }
interface EyeVariant extends PlainVariant {
  readonly pupils: { w: TransformWriter; travelXPx: number; travelYPx: number }[];
  readonly lids: { w: TransformWriter; topPx: number }[];
  readonly lashes: { w: TransformWriter; heightPx: number }[];
}
interface MouthVariant extends PlainVariant {
  readonly opens: { w: TransformWriter; minScale: number }[];
  readonly jaws: { w: TransformWriter; travelPx: number }[];
}

/** Everything that exists only while mounted. */
interface Mounted {
  readonly svg: SVGSVGElement;
  readonly xfBody: TransformWriter;
  readonly xfHead: TransformWriter;
  readonly xfBack: TransformWriter;
  readonly xfFeatures: TransformWriter;
  readonly xfEyeLeft: TransformWriter;
  readonly xfEyeRight: TransformWriter;
  readonly xfBrowLeft: TransformWriter;
  readonly xfBrowRight: TransformWriter;
  readonly xfMouth: TransformWriter;
  readonly layers: Readonly<Record<'mouth' | 'eyeLeft' | 'eyeRight' | 'browLeft' | 'browRight' | 'pose', Element>>;
  readonly faceParts: readonly AttrWriter[];
  readonly mouth: VariantSwitch<MouthVariant>;
  readonly eyeLeft: VariantSwitch<EyeVariant>;
  readonly eyeRight: VariantSwitch<EyeVariant>;
  readonly browLeft: VariantSwitch<PlainVariant>;
  readonly browRight: VariantSwitch<PlainVariant>;
  readonly pose: VariantSwitch<PlainVariant>;
  readonly attrs: Readonly<Record<'mouth' | 'eyes' | 'eyeLeft' | 'eyeRight' | 'brows' | 'pose' | 'jawOpen' | 'faceFound', AttrWriter>>;
  /** Control mode only: the rig mouth's display, every data-rig-part group, and data-controls. */
  readonly rig: {
    readonly mouthDisplay: AttrWriter;
    readonly parts: readonly { readonly w: TransformWriter; readonly at: number }[];
    readonly controlsAttr: AttrWriter;
  } | null;
}

/** Source of document-unique clipPath id prefixes across all mounted cutouts. */
let nextInstanceId = 0;

function svgEl(doc: Document, tag: string, attrs: Record<string, string> = {}): SVGElement {
  const el = doc.createElementNS(SVG_NS, tag) as SVGElement;
  for (const k in attrs) el.setAttribute(k, attrs[k]);
  return el;
}

/** Implementation of a cutout character from its art definition. */
export class CutoutRenderer implements ControllableCutoutCharacter {
  readonly kind = 'cutout' as const;
  readonly id: string;
  readonly displayName: string;

  private readonly registry: ArtworkRegistry;
  private readonly swaps: Record<SwapSlot, string | null> = { pose: null, mouth: null, eyes: null, brows: null };
  private poseDef: (PoseParts & { replacesFace?: boolean }) | null = null;
  private readonly motion = createMotionState();
  private readonly latches = createAutoLatches();
  private readonly resolved = createResolvedSwaps();
  private readonly xf = createTransformBuffer();
  private readonly eyeBlinks: (id: string) => boolean;
  private jawOpenCentis = 0;
  private jawOpenText = '0.00';
  private dom: Mounted | null = null;
  private readonly instancePrefix: string;
  /** Control mode state, allocated once when the renderer has a control rig. */
  private readonly controlValues: Float32Array | null;
  private readonly parts: Float64Array | null;
  /** Index of the rig's jaw control, the data-jaw-open readout in control mode. */
  private readonly jawControl: number;
  private controlled = false;
  /** Whether the data-rig-part groups may hold a deformation that normal mode must clear. */
  private rigPartsMoved = false;

  constructor(private readonly art: CutoutArt, private readonly control: CutoutControlRig | null = null) {
    this.id = art.id;
    this.displayName = art.displayName;
    this.registry = ArtworkRegistry.fromArt(art);
    this.eyeBlinks = (id) => this.registry.eyeBlinks(id);
    this.instancePrefix = `mimic-cutout-${nextInstanceId++}`;
    if (control !== null && control.artId !== art.id) throw new Error(`Control rig for "${control.artId}" cannot drive cutout "${art.id}"`);
    this.controlValues = control === null ? null : new Float32Array(control.rig.controlNames.length);
    this.parts = control === null ? null : createRigPartBuffer();
    this.jawControl = control === null ? -1 : control.rig.controlIndex[control.rig.roles.jaw];
  }

  /** The rig control mode reads; throws for a cutout built without one. */
  get controlRig(): StylisedRig {
    if (this.control === null) throw new Error(`Cutout "${this.id}" has no control rig`);
    return this.control.rig;
  }

  setControls(values: ArrayLike<number> | null): void {
    const buf = this.controlValues;
    if (buf === null) throw new Error(`Cutout "${this.id}" has no control rig`);
    this.controlled = values !== null;
    if (values === null) return;
    for (let i = 0; i < buf.length; i++) buf[i] = i < values.length ? values[i] : 0;
  }

  /** Every slot with its artwork, custom additions included (same array until artwork is added). */
  get slots() {
    return this.registry.slotInfo();
  }

  setSwap(slot: SwapSlot, artworkId: string | null): void {
    assertSwapSlot(slot);
    if (artworkId === null) {
      this.swaps[slot] = null;
      if (slot === 'pose') this.poseDef = null;
      return;
    }
    const def = this.registry.get(slot, artworkId); // throws on unknown ids
    this.swaps[slot] = artworkId;
    if (slot === 'pose') this.poseDef = def;
  }

  getSwaps(): SwapState {
    return { ...this.swaps };
  }

  addArtwork(slot: SwapSlot, def: AnyArtworkDef): void {
    this.registry.validate(slot, def);
    const doc = this.dom?.svg.ownerDocument ?? (typeof document === 'undefined' ? null : document);
    // Parse before registering, so invalid markup leaves the registry unchanged.
    if (doc !== null) parseSvgFragment(doc, def.svg.split('__ID__').join('x'), `${slot} artwork "${def.id}"`);
    this.registry.add(slot, def);
    if (this.dom !== null) this.buildVariant(this.dom, slot, def);
  }

  mount(container: HTMLElement): void {
    if (this.dom !== null) this.dispose();
    const doc = container.ownerDocument;
    const L = this.art.layout;
    const svg = svgEl(doc, 'svg', {
      viewBox: `0 0 ${L.viewBoxWidth} ${L.viewBoxHeight}`,
      preserveAspectRatio: 'xMidYMid meet',
      'data-testid': 'cutout-character',
      'data-character': this.id,
      role: 'img',
      'aria-label': this.displayName,
    }) as SVGSVGElement;
    // Fill the container; the viewBox keeps proportions and the page draws the backdrop.
    svg.setAttribute('width', '100%');
    svg.setAttribute('height', '100%');
    svg.style.display = 'block';
    svg.style.background = 'transparent';

    // One parse for the whole character: mount cost is dominated by parsing, not by element count.
    const variants = (slot: SwapSlot, side: string) => this.registry.list(slot).map((d) => this.variantMarkup(slot, d, side)).join('');
    const part = (name: string, inner: string) => `<g data-part="${name}">${inner}</g>`;
    const markup =
      part('body', this.art.body) +
      part('head',
        part('back', this.art.back) +
        part('skull', this.art.skull) +
        part('features',
          part('nose', this.art.nose) +
          part('mouth', variants('mouth', 'C') + (this.control ? `<g data-rig="mouth" display="none">${this.control.mouthMarkup}</g>` : '')) +
          part('eye-left', variants('eyes', 'L')) +
          part('eye-right', variants('eyes', 'R')) +
          part('brow-left', variants('brows', 'L')) +
          part('brow-right', variants('brows', 'R')) +
          part('pose', variants('pose', 'C'))) +
        part('front', this.art.front ?? ''));
    for (const child of parseSvgFragment(doc, markup, `cutout "${this.id}"`)) svg.appendChild(child);
    const find = (name: string) => svg.querySelector(`[data-part="${name}"]`)!;
    const body = find('body');
    const head = find('head');
    const back = find('back');
    const features = find('features');
    const nose = find('nose');
    const mouth = find('mouth');
    const eyeLeft = find('eye-left');
    const eyeRight = find('eye-right');
    const browLeft = find('brow-left');
    const browRight = find('brow-right');
    const pose = find('pose');

    const attr = (name: string) => new AttrWriter(svg, name);
    const dom: Mounted = {
      svg,
      xfBody: new TransformWriter(body),
      xfHead: new TransformWriter(head),
      xfBack: new TransformWriter(back),
      xfFeatures: new TransformWriter(features),
      xfEyeLeft: new TransformWriter(eyeLeft),
      xfEyeRight: new TransformWriter(eyeRight),
      xfBrowLeft: new TransformWriter(browLeft),
      xfBrowRight: new TransformWriter(browRight),
      xfMouth: new TransformWriter(mouth),
      layers: { mouth, eyeLeft, eyeRight, browLeft, browRight, pose },
      faceParts: [nose, mouth, eyeLeft, eyeRight, browLeft, browRight].map((el) => new AttrWriter(el, 'display')),
      mouth: new VariantSwitch(),
      eyeLeft: new VariantSwitch(),
      eyeRight: new VariantSwitch(),
      browLeft: new VariantSwitch(),
      browRight: new VariantSwitch(),
      pose: new VariantSwitch(),
      attrs: {
        mouth: attr('data-mouth'),
        eyes: attr('data-eyes'),
        eyeLeft: attr('data-eye-left'),
        eyeRight: attr('data-eye-right'),
        brows: attr('data-brows'),
        pose: attr('data-pose'),
        jawOpen: attr('data-jaw-open'),
        faceFound: attr('data-face-found'),
      },
      rig: this.control === null ? null : {
        mouthDisplay: new AttrWriter(mouth.querySelector('[data-rig="mouth"]')!, 'display'),
        parts: Array.from(svg.querySelectorAll('[data-rig-part]'), (el) => {
          const name = el.getAttribute('data-rig-part')!;
          if (!isRigPartName(name)) throw new Error(`Cutout "${this.id}" marks an unknown rig part "${name}"`);
          return { w: new TransformWriter(el), at: RigPart[name] };
        }),
        controlsAttr: attr('data-controls'),
      },
    };
    for (const slot of SWAP_SLOTS) for (const def of this.registry.list(slot)) this.wireVariant(dom, slot, def.id);
    this.dom = dom;
    container.appendChild(svg);
    this.writeFrame(dom);
  }

  /** Markup of one artwork group; `side` keeps clipPath ids unique between the two eye copies. */
  private variantMarkup(slot: SwapSlot, def: AnyArtworkDef, side: string): string {
    // Ids are validated against /^[A-Za-z0-9_-]+$/ by the registry, so they are safe in attributes.
    const inner = def.svg.split('__ID__').join(`${this.instancePrefix}-${slot}-${def.id}-${side}-`);
    return `<g data-art="${def.id}" display="none">${inner}</g>`;
  }

  /** Build and wire artwork added after mount. */
  private buildVariant(dom: Mounted, slot: SwapSlot, def: AnyArtworkDef): void {
    const doc = dom.svg.ownerDocument;
    const targets: [Element, string][] =
      slot === 'eyes' ? [[dom.layers.eyeLeft, 'L'], [dom.layers.eyeRight, 'R']]
      : slot === 'brows' ? [[dom.layers.browLeft, 'L'], [dom.layers.browRight, 'R']]
      : [[slot === 'mouth' ? dom.layers.mouth : dom.layers.pose, 'C']];
    for (const [layer, side] of targets) {
      for (const el of parseSvgFragment(doc, this.variantMarkup(slot, def, side), `${slot} artwork "${def.id}"`)) layer.appendChild(el);
    }
    this.wireVariant(dom, slot, def.id);
  }

  /** Register the built artwork group(s) of `id` with their layer switches and live roles. */
  private wireVariant(dom: Mounted, slot: SwapSlot, id: string): void {
    const art = (layer: Element) => Array.from(layer.children).find((c) => c.getAttribute('data-art') === id)!;
    const roles = (el: Element, role: string) => Array.from(el.querySelectorAll(`[data-role="${role}"]`));
    if (slot === 'eyes') {
      for (const [layer, sw] of [[dom.layers.eyeLeft, dom.eyeLeft], [dom.layers.eyeRight, dom.eyeRight]] as const) {
        const el = art(layer);
        sw.add(id, {
          el,
          pupils: roles(el, 'pupil').map((p) => ({
            w: new TransformWriter(p), travelXPx: numAttr(p, 'data-travel-x', 0), travelYPx: numAttr(p, 'data-travel-y', 0),
          })),
          lids: roles(el, 'lid').map((p) => ({ w: new TransformWriter(p), topPx: numAttr(p, 'data-top', 0) })),
          lashes: roles(el, 'lash').map((p) => ({ w: new TransformWriter(p), heightPx: numAttr(p, 'data-height', 0) })),
        });
      }
    } else if (slot === 'brows') {
      dom.browLeft.add(id, { el: art(dom.layers.browLeft) });
      dom.browRight.add(id, { el: art(dom.layers.browRight) });
    } else if (slot === 'mouth') {
      const el = art(dom.layers.mouth);
      dom.mouth.add(id, {
        el,
        opens: roles(el, 'mouth-open').map((p) => ({ w: new TransformWriter(p), minScale: numAttr(p, 'data-min-scale', 0.3) })),
        jaws: roles(el, 'jaw').map((p) => ({ w: new TransformWriter(p), travelPx: numAttr(p, 'data-travel', 0) })),
      });
    } else {
      dom.pose.add(id, { el: art(dom.layers.pose) });
    }
  }

  render(rig: RigFrame): void {
    updateMotion(this.motion, rig);
    updateLatches(this.latches, this.motion);
    resolveSwaps(this.swaps, this.poseDef, this.latches, this.eyeBlinks, this.resolved);
    const jaw = this.controlled ? unit(this.controlValues![this.jawControl]) : clamp(this.motion.jawOpen, 0, 1);
    const centis = Math.round(jaw * 100);
    if (centis !== this.jawOpenCentis) {
      this.jawOpenCentis = centis;
      this.jawOpenText = (centis / 100).toFixed(2);
    }
    if (this.dom !== null) this.writeFrame(this.dom);
  }

  private writeFrame(dom: Mounted): void {
    const m = this.motion;
    const xf = computeTransforms(m, this.art.layout, this.xf);
    dom.xfBody.setFrom(xf, Xf.Body);
    dom.xfHead.setFrom(xf, Xf.Head);
    dom.xfBack.setFrom(xf, Xf.Back);
    dom.xfFeatures.setFrom(xf, Xf.Features);
    if (this.controlled) this.writeControlledFace(dom);
    else this.writeSwappedFace(dom, xf);
    dom.attrs.jawOpen.set(this.jawOpenText);
    dom.attrs.faceFound.set(m.faceFound ? 'true' : 'false');
  }

  /** Control mode: neutral artwork, every part placed by the rig's deformation. */
  private writeControlledFace(dom: Mounted): void {
    const parts = this.control!.deformInto(this.controlValues!, this.parts!);
    const P = RigPart;
    dom.xfEyeLeft.setFrom(parts, P.EyeScreenLeft);
    dom.xfEyeRight.setFrom(parts, P.EyeScreenRight);
    dom.xfBrowLeft.setFrom(parts, P.BrowScreenLeft);
    dom.xfBrowRight.setFrom(parts, P.BrowScreenRight);
    dom.xfMouth.setFrom(parts, P.Mouth);
    const L = CONTROL_MODE_LABELS;
    dom.mouth.show(null);
    dom.eyeLeft.show(L.eyes);
    dom.eyeRight.show(L.eyes);
    dom.browLeft.show(L.brows);
    dom.browRight.show(L.brows);
    dom.pose.show(null);
    for (let i = 0; i < dom.faceParts.length; i++) dom.faceParts[i].set('inline');
    const rig = dom.rig!;
    rig.mouthDisplay.set('inline');
    for (let i = 0; i < rig.parts.length; i++) rig.parts[i].w.setFrom(parts, rig.parts[i].at);
    this.rigPartsMoved = true;
    this.writeControlledEye(dom.eyeLeft.current, parts, P.PupilScreenLeft, P.LidScreenLeft, P.LashScreenLeft, 1);
    this.writeControlledEye(dom.eyeRight.current, parts, P.PupilScreenRight, P.LidScreenRight, P.LashScreenRight, -1);

    const a = dom.attrs;
    a.mouth.set(L.mouth);
    a.eyes.set(L.eyes);
    a.eyeLeft.set(L.eyes);
    a.eyeRight.set(L.eyes);
    a.brows.set(L.brows);
    a.pose.set(L.pose);
    rig.controlsAttr.set(this.control!.rig.id);
  }

  private writeControlledEye(eye: EyeVariant | null, parts: Float64Array, pupil: number, lid: number, lash: number, mirrorX: 1 | -1): void {
    if (eye === null) return;
    // Gaze stays the performer's, added to the rig's pupil scale (see writeEye for the signs).
    const gx = clamp(this.motion.gazeX, -1, 1) * mirrorX;
    const gy = -clamp(this.motion.gazeY, -1, 1);
    for (const p of eye.pupils) p.w.set(parts[pupil], parts[pupil + 1], parts[pupil + 2], parts[pupil + 3], parts[pupil + 4] + gx * p.travelXPx, parts[pupil + 5] + gy * p.travelYPx);
    for (const l of eye.lids) l.w.setFrom(parts, lid);
    for (const l of eye.lashes) l.w.setFrom(parts, lash);
  }

  /** Normal mode: artwork chosen per frame by the swap logic, moved by the RigFrame channels. */
  private writeSwappedFace(dom: Mounted, xf: Float64Array): void {
    const m = this.motion;
    const r = this.resolved;
    if (dom.rig !== null) {
      dom.rig.mouthDisplay.set('none');
      dom.rig.controlsAttr.set('off');
      // Put the ears and nose back where the artwork drew them, once, after control mode.
      if (this.rigPartsMoved) for (const p of dom.rig.parts) p.w.set(1, 0, 0, 1, 0, 0);
      this.rigPartsMoved = false;
    }
    dom.xfEyeLeft.setFrom(xf, Xf.EyeLeft);
    dom.xfEyeRight.setFrom(xf, Xf.EyeRight);
    dom.xfBrowLeft.setFrom(xf, Xf.BrowLeft);
    dom.xfBrowRight.setFrom(xf, Xf.BrowRight);
    dom.xfMouth.setFrom(xf, Xf.Mouth);

    dom.mouth.show(r.mouth);
    dom.eyeLeft.show(r.eyeLeft);
    dom.eyeRight.show(r.eyeRight);
    dom.browLeft.show(r.brows);
    dom.browRight.show(r.brows);
    dom.pose.show(this.swaps.pose);
    const faceDisplay = this.poseDef?.replacesFace === true ? 'none' : 'inline';
    for (let i = 0; i < dom.faceParts.length; i++) dom.faceParts[i].set(faceDisplay);

    // Roles of the visible artwork only: hidden groups keep stale transforms, refreshed when shown.
    const mouth = dom.mouth.current;
    if (mouth !== null) {
      const widen = 1 + 0.15 * clamp(m.mouthStretch, 0, 1);
      for (const o of mouth.opens) o.w.set(widen, 0, 0, mouthOpenScale(o.minScale, m.jawOpen), 0, 0);
      for (const j of mouth.jaws) j.w.set(1, 0, 0, 1, 0, clamp(m.jawOpen, 0, 1) * j.travelPx);
    }
    // The right eye's group is mirrored, so its gaze x is negated to look the same way on screen.
    this.writeEye(dom.eyeLeft.current, m.eyeOpenScreenLeft, 1);
    this.writeEye(dom.eyeRight.current, m.eyeOpenScreenRight, -1);

    const a = dom.attrs;
    a.mouth.set(r.mouth);
    a.eyes.set(r.eyeLeft === r.eyeRight ? r.eyeLeft : eyesLabel(r));
    a.eyeLeft.set(r.eyeLeft);
    a.eyeRight.set(r.eyeRight);
    a.brows.set(r.brows);
    a.pose.set(r.pose);
  }

  private writeEye(eye: EyeVariant | null, eyeOpen: number, mirrorX: 1 | -1): void {
    if (eye === null) return;
    const gx = clamp(this.motion.gazeX, -1, 1) * mirrorX;
    // Rig gaze +y = up; SVG +y = down.
    const gy = -clamp(this.motion.gazeY, -1, 1);
    for (const p of eye.pupils) p.w.set(1, 0, 0, 1, gx * p.travelXPx, gy * p.travelYPx);
    const c = lidClosure(eyeOpen);
    // Lid scales down from its top edge: y' = top + c·(y − top).
    for (const l of eye.lids) l.w.set(1, 0, 0, c, 0, l.topPx * (1 - c));
    for (const l of eye.lashes) l.w.set(1, 0, 0, 1, 0, c * l.heightPx);
  }

  resize(_widthPx: number, _heightPx: number): void {
    // Nothing to do: the viewBox with preserveAspectRatio scales the artwork to any container.
  }

  debugState(): CharacterDebugState {
    if (this.controlled) {
      const L = CONTROL_MODE_LABELS;
      return {
        character: this.id, mouth: L.mouth, eyes: L.eyes, eyeLeft: L.eyes, eyeRight: L.eyes, brows: L.brows, pose: L.pose,
        controls: this.control!.rig.id, jawOpen: this.jawOpenText, faceFound: this.motion.faceFound ? 'true' : 'false',
      };
    }
    const r = this.resolved;
    return {
      character: this.id,
      mouth: r.mouth,
      eyes: eyesLabel(r),
      eyeLeft: r.eyeLeft,
      eyeRight: r.eyeRight,
      brows: r.brows,
      pose: r.pose,
      jawOpen: this.jawOpenText,
      faceFound: this.motion.faceFound ? 'true' : 'false',
    };
  }

  dispose(): void {
    this.dom?.svg.remove();
    this.dom = null;
  }
}
