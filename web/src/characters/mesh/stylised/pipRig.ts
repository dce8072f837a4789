/**
 * Pip's rig: a round, big-eyed, tiny-mouthed sprite. Most of its acting is in the eyes and brows;
 * the mouth has few shapes (a grin, a pout, a tiny "oh"). Pure: no three.js, no DOM.
 */
import { defineRig } from './rig';

export const PIP_RIG = defineRig({
  id: 'pip',
  displayName: 'Pip',
  controls: {
    browUpL: 'whole left brow lifts',
    browUpR: 'whole right brow lifts',
    browWorry: 'inner ends of both brows rise, outer ends sink',
    browAngryL: 'left brow inner end drops and pulls in',
    browAngryR: 'right brow inner end drops and pulls in',
    lidsWideL: 'left lids open wide',
    lidsWideR: 'right lids open wide',
    blinkL: 'left lids meet',
    blinkR: 'right lids meet',
    squintL: 'left lower lid and cheek push up',
    squintR: 'right lower lid and cheek push up',
    jawDrop: 'jaw swings open',
    mouthOh: 'tiny mouth rounds and pushes forward',
    grinL: 'left mouth corner lifts and widens',
    grinR: 'right mouth corner lifts and widens',
    frownL: 'left mouth corner turns down',
    frownR: 'right mouth corner turns down',
    mouthTense: 'mouth pulls wide and flat, lower lip down',
    noseScrunch: 'nose lifts, upper lip follows, lower lids rise',
    cheeksPuffed: 'cheeks balloon out',
  },
  mapping: {
    browUpL: [['browOuterUpLeft', 1], ['browInnerUp', 0.5]],
    browUpR: [['browOuterUpRight', 1], ['browInnerUp', 0.5]],
    browWorry: [['browInnerUp', 1], ['browDownLeft', -0.3], ['browDownRight', -0.3]],
    browAngryL: [['browDownLeft', 1]],
    browAngryR: [['browDownRight', 1]],
    lidsWideL: [['eyeWideLeft', 1]],
    lidsWideR: [['eyeWideRight', 1]],
    blinkL: [['eyeBlinkLeft', 1]],
    blinkR: [['eyeBlinkRight', 1]],
    squintL: [['eyeSquintLeft', 0.8], ['cheekSquintLeft', 0.5]],
    squintR: [['eyeSquintRight', 0.8], ['cheekSquintRight', 0.5]],
    jawDrop: [['jawOpen', 1]],
    mouthOh: [['mouthFunnel', 1], ['mouthPucker', 0.6]],
    grinL: [['mouthSmileLeft', 1]],
    grinR: [['mouthSmileRight', 1]],
    frownL: { terms: [['mouthFrownLeft', 1], ['mouthPressLeft', 0.2]], bias: -0.05 },
    frownR: { terms: [['mouthFrownRight', 1], ['mouthPressRight', 0.2]], bias: -0.05 },
    mouthTense: [['mouthStretchLeft', 0.5], ['mouthStretchRight', 0.5], ['mouthLowerDownLeft', 0.25], ['mouthLowerDownRight', 0.25]],
    noseScrunch: [['noseSneerLeft', 0.5], ['noseSneerRight', 0.5], ['mouthUpperUpLeft', 0.3], ['mouthUpperUpRight', 0.3]],
    cheeksPuffed: [['cheekPuff', 1]],
  },
  keyPoses: {
    anger: { browAngryL: 1, browAngryR: 1, squintL: 0.4, squintR: 0.4, frownL: 0.5, frownR: 0.5, noseScrunch: 0.3, mouthTense: 0.2 },
    disgust: { noseScrunch: 1, browAngryL: 0.4, browAngryR: 0.4, squintL: 0.5, squintR: 0.5, frownL: 0.4, frownR: 0.4 },
    fear: { browUpL: 0.6, browUpR: 0.6, browWorry: 1, lidsWideL: 1, lidsWideR: 1, mouthTense: 1, jawDrop: 0.25 },
    joy: { grinL: 1, grinR: 1, squintL: 0.5, squintR: 0.5, browUpL: 0.2, browUpR: 0.2, jawDrop: 0.15 },
    neutral: {},
    sadness: { browWorry: 1, frownL: 1, frownR: 1, blinkL: 0.3, blinkR: 0.3 },
    surprise: { browUpL: 1, browUpR: 1, lidsWideL: 1, lidsWideR: 1, jawDrop: 0.7, mouthOh: 0.6 },
  },
  roles: { jaw: 'jawDrop', blinkL: 'blinkL', blinkR: 'blinkR' },
});

export type PipControl = (typeof PIP_RIG.controlNames)[number];
