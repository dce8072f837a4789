/**
 * One frame's pose of a stylised character from a RigFrame — its rig controls (the geometric
 * mapping, or the retarget pose of seed 001 as is or blended with the live jaw, lids and gaze), the
 * gaze it looks with, and where the figure stands — in one place, so the live character
 * (stylisedCharacter.ts) and the take's GLB export (takes/export/glb.ts) move it alike.
 * Pure arithmetic: no three.js.
 */
import type { RigFrame } from '../../types';
import { blinkFromEyeOpen } from '../blendshapeMorphs';
import type { StylisedDesign } from './design';
import { applyRigMapping, compileRigMapping, type CompiledRigMapping } from './rig';
import { composeRetargetControls, measuredControls, type RoleIndex } from './retargetControls';
import type { RetargetMode } from '../../../rig/retargetPose';

/** How far head pose moves the figure; damped and clamped so the head never leaves the panel. */
export const FIGURE_POSE = {
  maxAngle: 0.9,
  /** Share of the head rotation the neck bone takes (the head bone turns the rest). */
  neckShare: 0.3,
  offsetGain: 0.6,
  maxOffset: 0.5,
  minScale: 0.85,
  maxScale: 1.2,
  gazeYaw: 0.35,
  gazePitch: 0.25,
} as const;

/** Clamp, with non-finite input at 0 (a bad pose channel must not fling the head). */
export function clampPose(v: number, limit: number): number {
  return Number.isFinite(v) ? Math.max(-limit, Math.min(limit, v)) : 0;
}

/** Euler angles (x, y, z; order YXZ) of the neck and the head bone for a head rotation (RigFrame conventions). */
export function headBoneRotations(pitch: number, yaw: number, roll: number): { neck: [number, number, number]; head: [number, number, number] } {
  const a = FIGURE_POSE.maxAngle;
  const p = -clampPose(pitch, a);
  const y = clampPose(yaw, a);
  const r = clampPose(roll, a);
  const n = FIGURE_POSE.neckShare;
  return { neck: [n * p, n * y, n * r], head: [(1 - n) * p, (1 - n) * y, (1 - n) * r] };
}

/** Euler angles (x, y, z; order YXZ) of an eye at rest yaw `restYaw` looking at gaze (x, y) in [-1, 1]. */
export function eyeRotation(gazeX: number, gazeY: number, restYaw: number): [number, number, number] {
  return [-clampPose(gazeY, 1) * FIGURE_POSE.gazePitch, restYaw + clampPose(gazeX, 1) * FIGURE_POSE.gazeYaw, 0];
}

export interface StylisedFramePose {
  /** Rig controls in the rig's order (the poser's buffer: overwritten by the next frame). */
  readonly controls: Float32Array;
  /** The gaze the eyes take (0, 0 when the retarget pose owns the eyes). */
  readonly gazeX: number;
  readonly gazeY: number;
  /** The figure's position (its design's offset included) and uniform scale. */
  readonly x: number;
  readonly y: number;
  readonly scale: number;
  /** The retarget pose this frame showed (mode, database entry, its label), or geometric. */
  readonly retargetMode: RetargetMode;
  readonly retargetEntry: number;
  readonly retargetLabel: string;
}

export class StylisedPoser {
  /** Compiled once: the Mirror setting picks one per frame without recompiling. */
  private readonly mirrored: CompiledRigMapping;
  private readonly puppet: CompiledRigMapping;
  private readonly controls: Float32Array;
  /** The geometric mapping's controls, for blend mode's live jaw and lids. */
  private readonly live: Float32Array;
  private readonly roleIndex: RoleIndex;
  readonly jaw: number;

  constructor(private readonly design: StylisedDesign) {
    const rig = design.rig;
    this.mirrored = compileRigMapping(rig, true);
    this.puppet = compileRigMapping(rig, false);
    this.controls = new Float32Array(rig.controlNames.length);
    this.live = new Float32Array(rig.controlNames.length);
    this.jaw = rig.controlIndex[rig.roles.jaw];
    this.roleIndex = { jaw: this.jaw, blinkL: rig.controlIndex[rig.roles.blinkL], blinkR: rig.controlIndex[rig.roles.blinkR], measured: measuredControls(rig) };
  }

  pose(rig: RigFrame): StylisedFramePose {
    const c = this.controls;
    const live = this.live;
    applyRigMapping(rig.mirrored ? this.mirrored : this.puppet, rig.blendshapes, live);
    if (rig.autoBlink) {
      // Auto-blink lives in the screen-sided eye-open channels; own left is screen-right.
      live[this.roleIndex.blinkL] = blinkFromEyeOpen(rig.eyeOpenScreenRight);
      live[this.roleIndex.blinkR] = blinkFromEyeOpen(rig.eyeOpenScreenLeft);
    }
    const pose = rig.retarget;
    const retargeted = pose !== undefined && pose.characterId === this.design.rig.id && pose.controls.length === c.length;
    const gazeLive = retargeted ? composeRetargetControls(c, live, pose, this.roleIndex, rig.autoBlink) : (c.set(live), true);
    const scale = Number.isFinite(rig.headScale) ? Math.min(FIGURE_POSE.maxScale, Math.max(FIGURE_POSE.minScale, rig.headScale)) : 1;
    let y = this.design.view.offsetY + clampPose(rig.headOffsetY * FIGURE_POSE.offsetGain, FIGURE_POSE.maxOffset);
    // Idle breathing while the performer is away, so the character does not freeze.
    if (!rig.faceFound) y += 0.02 * Math.sin(rig.timestampMs / 650);
    return {
      controls: c,
      gazeX: gazeLive ? rig.gazeX : 0,
      gazeY: gazeLive ? rig.gazeY : 0,
      x: clampPose(rig.headOffsetX * FIGURE_POSE.offsetGain, FIGURE_POSE.maxOffset),
      y,
      scale,
      retargetMode: retargeted ? pose.mode : 'geometric',
      retargetEntry: retargeted ? pose.entry : -1,
      retargetLabel: retargeted ? pose.label : '',
    };
  }
}
