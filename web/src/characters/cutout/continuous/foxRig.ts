/**
 * The rig of the cutout fox (Pip the Fox, art/fox.ts): artist-named controls that deform its
 * neutral artwork (foxDeform.ts), described with the mesh characters' rig type so seed 001's
 * database and retrieval steps read a cutout pose exactly like a mesh one. The ears act as much as
 * the brows, the eyes squash and widen inside their outlines, and the fox's "w" mouth opens from
 * its centre while the corners travel on their own. Pure: no DOM.
 */
import { defineRig } from '../../mesh/stylised/rig';

export const FOX_RIG = defineRig({
  id: 'fox',
  displayName: 'Pip the Fox',
  controls: {
    earsPerk: 'ears stand taller and turn in',
    earsBack: 'ears fold back and out, flat to the head',
    browUpL: 'left brow lifts',
    browUpR: 'right brow lifts',
    browAngryL: 'left brow inner end drops and pulls towards the nose; the lid above the eye follows into a glare',
    browAngryR: 'right brow inner end drops and pulls towards the nose; the lid above the eye follows into a glare',
    browSorrow: 'inner ends of both brows rise, outer ends sink; the lids droop at the outer corners',
    blinkL: 'left upper lid comes down over the eye',
    blinkR: 'right upper lid comes down over the eye',
    lidsWide: 'both eyes open taller and wider, pupils shrink',
    squintL: 'left lower lid pushes up, squashing the eye from below',
    squintR: 'right lower lid pushes up, squashing the eye from below',
    jawDrop: 'lower lip drops from the middle of the mouth, the mouth opens',
    smileL: 'left mouth corner lifts and pulls out',
    smileR: 'right mouth corner lifts and pulls out',
    frownL: 'left mouth corner turns down',
    frownR: 'right mouth corner turns down',
    lipsStretch: 'both mouth corners pull out wide, the lower lip dips a little',
    mouthRound: 'mouth narrows and rounds into an "oh"',
    snarl: 'upper lip lifts off the teeth, nose wrinkles up',
    lipsPress: 'lips press into a flat, thin line',
  },
  // Written as a puppet is wired (…L reads …Left); compileRigMapping mirrors for the performer.
  mapping: {
    earsPerk: { terms: [['browOuterUpLeft', 0.4], ['browOuterUpRight', 0.4], ['eyeWideLeft', 0.3], ['eyeWideRight', 0.3]], bias: -0.05 },
    earsBack: { terms: [['browDownLeft', 0.4], ['browDownRight', 0.4], ['noseSneerLeft', 0.3], ['noseSneerRight', 0.3]], bias: -0.05 },
    browUpL: [['browOuterUpLeft', 1], ['browInnerUp', 0.4]],
    browUpR: [['browOuterUpRight', 1], ['browInnerUp', 0.4]],
    browAngryL: [['browDownLeft', 1]],
    browAngryR: [['browDownRight', 1]],
    browSorrow: [['browInnerUp', 1], ['browDownLeft', -0.3], ['browDownRight', -0.3]],
    blinkL: [['eyeBlinkLeft', 1]],
    blinkR: [['eyeBlinkRight', 1]],
    lidsWide: [['eyeWideLeft', 0.5], ['eyeWideRight', 0.5]],
    squintL: [['eyeSquintLeft', 1], ['cheekSquintLeft', 0.5]],
    squintR: [['eyeSquintRight', 1], ['cheekSquintRight', 0.5]],
    jawDrop: [['jawOpen', 1]],
    smileL: [['mouthSmileLeft', 1]],
    smileR: [['mouthSmileRight', 1]],
    frownL: { terms: [['mouthFrownLeft', 1]], bias: -0.05 },
    frownR: { terms: [['mouthFrownRight', 1]], bias: -0.05 },
    lipsStretch: [['mouthStretchLeft', 0.5], ['mouthStretchRight', 0.5], ['mouthLowerDownLeft', 0.2], ['mouthLowerDownRight', 0.2]],
    mouthRound: [['mouthFunnel', 1], ['mouthPucker', 0.6]],
    snarl: [['noseSneerLeft', 0.5], ['noseSneerRight', 0.5], ['mouthUpperUpLeft', 0.4], ['mouthUpperUpRight', 0.4]],
    lipsPress: [['mouthPressLeft', 0.5], ['mouthPressRight', 0.5], ['mouthRollLower', 0.3], ['mouthRollUpper', 0.3]],
  },
  keyPoses: {
    anger: { browAngryL: 1, browAngryR: 1, squintL: 0.4, squintR: 0.4, earsBack: 0.7, snarl: 0.5, lipsPress: 0.5, frownL: 0.3, frownR: 0.3 },
    disgust: { snarl: 1, squintL: 0.6, squintR: 0.6, browAngryL: 0.4, browAngryR: 0.4, frownL: 0.4, frownR: 0.4, earsBack: 0.3 },
    fear: { browSorrow: 1, browUpL: 0.6, browUpR: 0.6, lidsWide: 1, earsBack: 1, lipsStretch: 1, jawDrop: 0.25 },
    joy: { smileL: 1, smileR: 1, squintL: 0.5, squintR: 0.5, earsPerk: 0.6, browUpL: 0.2, browUpR: 0.2, jawDrop: 0.3 },
    neutral: {},
    sadness: { browSorrow: 1, frownL: 1, frownR: 1, earsBack: 0.5, blinkL: 0.3, blinkR: 0.3 },
    surprise: { browUpL: 1, browUpR: 1, lidsWide: 1, earsPerk: 1, jawDrop: 0.7, mouthRound: 0.5 },
  },
  roles: { jaw: 'jawDrop', blinkL: 'blinkL', blinkR: 'blinkR' },
});

export type FoxControl = (typeof FOX_RIG.controlNames)[number];
