/**
 * The stylised mesh characters (Pip, Grumbold, Fennick): a StylisedFigure on a MeshStage, its rig
 * controls driven from the RigFrame's blendshapes through the rig's geometric mapping — or, when
 * the frame carries a retarget pose for this character (seed 001), from the database entry the
 * retrieval chose: as is (perceptual) or with the live jaw, lids and gaze on top (blend). Head pose
 * on the head bone, gaze on the eyes. Without WebGL it shows the stage's message like Mochi.
 */
import type { Character, CharacterDebugState, MountOptions, RigFrame } from '../../types';
import { MeshStage, nextTask, round2 } from '../meshStage';
import type { StylisedDesign } from './design';
import { FENNICK_DESIGN } from './fennickDesign';
import { GRUMBOLD_DESIGN } from './grumboldDesign';
import { PIP_DESIGN } from './pipDesign';
import { StylisedPoser } from './framePose';
import type { RetargetMode } from '../../../rig/retargetPose';
import { StylisedFigure } from './stylisedFigure';
import { headData, prepareHeadData, type StylisedHeadData } from './stylisedGeometry';

/** Every stylised design, in menu order. */
export const STYLISED_DESIGNS: readonly StylisedDesign[] = [PIP_DESIGN, GRUMBOLD_DESIGN, FENNICK_DESIGN];

export const PIP_ID = PIP_DESIGN.rig.id;
export const GRUMBOLD_ID = GRUMBOLD_DESIGN.rig.id;
export const FENNICK_ID = FENNICK_DESIGN.rig.id;

class StylisedCharacter implements Character {
  readonly id: string;
  readonly displayName: string;
  readonly kind = 'mesh' as const;

  /** The frame's controls, gaze and placement (framePose.ts; the GLB export poses the figure with the same). */
  private readonly poser: StylisedPoser;
  /** The controls last drawn (debug state, the jaw attribute). */
  private readonly controls: Float32Array;
  private retargetMode: RetargetMode = 'geometric';
  private retargetEntry = -1;
  private retargetLabel = '';
  private readonly jaw: number;
  private stage: MeshStage | null = null;
  private figure: StylisedFigure | null = null;
  private setup: Promise<void> | null = null;
  private faceFound = false;

  constructor(private readonly design: StylisedDesign) {
    const rig = design.rig;
    this.id = rig.id;
    this.displayName = rig.displayName;
    this.poser = new StylisedPoser(design);
    this.controls = new Float32Array(rig.controlNames.length);
    this.jaw = this.poser.jaw;
  }

  mount(container: HTMLElement, options: MountOptions = {}): void {
    if (this.stage) this.dispose();
    const { halfWidth, halfHeight } = this.design.view;
    // Room for the largest head scale and offset the pose allows.
    const stage = new MeshStage(container, { characterId: this.id, halfWidth, halfHeight });
    this.stage = stage;
    this.writeAttrs();
    if (stage.webgl !== 'ok' || options.deferSetup) return;
    this.attach(headData(this.design));
    stage.draw();
  }

  prepare(): Promise<void> {
    const stage = this.stage;
    if (!stage || stage.webgl !== 'ok' || this.figure) return this.setup ?? Promise.resolve();
    this.setup ??= this.setUpInSlices(stage);
    return this.setup;
  }

  /** The deferred mount: geometry over several tasks, shaders compiled, then the first draw. */
  private async setUpInSlices(stage: MeshStage): Promise<void> {
    // A dispose() or a new mount meanwhile replaces this.stage: then stop touching this one.
    const live = () => this.stage === stage;
    const data = await prepareHeadData(this.design, nextTask);
    if (!live()) return;
    this.attach(data);
    await nextTask();
    if (!live()) return;
    await stage.compile();
    if (!live()) return;
    await nextTask();
    if (live()) stage.draw();
  }

  private attach(data: StylisedHeadData): void {
    const figure = new StylisedFigure(this.design, data);
    this.stage!.scene.add(figure.object);
    this.figure = figure;
  }

  render(rig: RigFrame): void {
    const stage = this.stage;
    const figure = this.figure;
    if (!stage || !figure) return;
    this.faceFound = rig.faceFound;
    const p = this.poser.pose(rig);
    this.retargetMode = p.retargetMode;
    this.retargetEntry = p.retargetEntry;
    this.retargetLabel = p.retargetLabel;
    this.controls.set(p.controls);
    figure.setControls(p.controls);
    figure.setHeadRotation(rig.headPitchRad, rig.headYawRad, rig.headRollRad);
    figure.setGaze(p.gazeX, p.gazeY);
    figure.object.position.set(p.x, p.y, 0);
    figure.object.scale.setScalar(p.scale);
    this.writeAttrs();
    stage.draw();
  }

  /** The semantic data-* attributes the e2e tests read (Mochi's two, and which database entry is shown). */
  private writeAttrs(): void {
    this.stage?.setNumberAttr('jaw-open', this.figure ? this.controls[this.jaw] : 0);
    this.stage?.setAttr('face-found', String(this.faceFound));
    this.stage?.setAttr('retarget-mode', this.retargetMode);
    this.stage?.setAttr('retarget-entry', String(this.retargetEntry));
    this.stage?.setAttr('retarget-label', this.retargetLabel);
  }

  resize(widthPx: number, heightPx: number): void {
    this.stage?.resize(widthPx, heightPx);
    this.stage?.draw();
  }

  debugState(): CharacterDebugState {
    const names = this.design.rig.controlNames;
    const c = this.figure ? this.controls : new Float32Array(names.length);
    const top = names
      .map((name, i) => [name, c[i]] as const)
      .filter(([, v]) => v > 0)
      .sort((a, b) => b[1] - a[1])
      .slice(0, 3);
    const state: Record<string, string | number> = {
      character: this.id,
      webgl: this.stage?.webgl ?? 'unavailable',
      jawOpen: round2(c[this.jaw]),
      faceFound: this.faceFound ? 'true' : 'false',
      topControls: top.map(([n, v]) => `${n}=${round2(v)}`).join(' '),
      retargetMode: this.retargetMode,
      ...(this.retargetEntry >= 0 ? { retargetEntry: this.retargetEntry, retargetLabel: this.retargetLabel } : {}),
    };
    for (const [n, v] of top) state[`control.${n}`] = round2(v);
    return state;
  }

  dispose(): void {
    this.figure?.dispose();
    this.figure = null;
    this.stage?.dispose();
    this.stage = null;
    this.setup = null;
    this.faceFound = false;
    this.controls.fill(0);
    this.retargetMode = 'geometric';
    this.retargetEntry = -1;
    this.retargetLabel = '';
  }
}

/** A stylised character (unmounted) by id; null for an id that is not one. */
export function createStylisedCharacter(id: string): Character | null {
  const design = STYLISED_DESIGNS.find((d) => d.rig.id === id);
  return design ? new StylisedCharacter(design) : null;
}
