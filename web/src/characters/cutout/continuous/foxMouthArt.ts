/**
 * The fox's mouth as pieces a continuous rig can move (the swap artwork has one path per mouth
 * shape, which no matrix can open). Each half is drawn for x ≥ 0 in a "chord frame": the mouth
 * centre at (0, 0), its corner at (HALF_WIDTH, 0), so one matrix per piece puts the centre and the
 * corner anywhere and the shape in between follows (foxDeform.ts); the left half is the same
 * drawing mirrored by its matrix. At rest the upper lips reproduce the 'closed' artwork's "w".
 *
 * Why three pieces per half: the interior is a triangle between the upper and lower lip chords
 * (any affine map keeps a triangle exact, so it never gaps or spills), the lower lip is a
 * crescent under the lower chord that grows with the opening (so the open mouth has a round
 * bottom), and the upper lip carries a cream fill between its chord and its curl, which hides the
 * interior's straight top edge behind the curved lip line.
 */
import { FOX_COLOURS as C } from '../art/fox';

/** Half the mouth's width at rest, and the corners' height above the centre (mouth-local px). */
export const MOUTH_HALF_WIDTH = 20;
export const MOUTH_REST_CORNER_Y = -2;
/** Deepest the lower lip's crescent gets (crescent frame px, drawn at this depth). */
export const LOWER_LIP_DEPTH = 16;
/** Lip thickness: the outer lip landmarks sit this far outside the lip lines. */
export const LIP_THICKNESS_PX = 5;

const W = MOUTH_HALF_WIDTH;
const G = LOWER_LIP_DEPTH;
const line = `stroke="${C.line}" stroke-width="4.5" stroke-linecap="round" stroke-linejoin="round"`;

// The rest curl 'M0 0 Q10 8 20 -2' of the closed mouth, re-expressed relative to its chord.
const CURL = `M0 0 Q${W / 2} ${8 - MOUTH_REST_CORNER_Y / 2} ${W} 0`;

const half = (side: 'Left' | 'Right') => ({
  // The apex (0, 1) is scaled to the opening; the 0.5 px past the centre overlaps the other half.
  interior: `<g data-rig-part="InteriorScreen${side}"><path d="M-0.5 0 L${W} 0 L-0.5 1 Z" fill="${C.mouthIn}"/></g>`,
  lower: `<g data-rig-part="LowerLipScreen${side}">
    <path d="M-0.5 -1 L${W} 0 Q${W / 2} ${G} 0 ${G} L-0.5 ${G} Z" fill="${C.mouthIn}"/>
    <path d="M0 ${0.4 * G} Q${0.35 * W} ${0.4 * G} ${W / 2} ${0.68 * G} Q${W / 4} ${0.96 * G} 0 ${0.96 * G} Z" fill="${C.tongue}"/>
    <path d="M${W} 0 Q${W / 2} ${G} 0 ${G}" fill="none" ${line}/>
  </g>`,
  // The cream reaches 1 px above the chord so anti-aliasing leaves no dark seam along it.
  upper: `<g data-rig-part="UpperLipScreen${side}">
    <path d="${CURL} L${W} -1 L0 -1 Z" fill="${C.cream}"/>
    <path d="${CURL}" fill="none" ${line}/>
  </g>`,
});

const L = half('Left');
const R = half('Right');

/** Back to front: both interiors, both lower lips, both upper lips, so no half covers the other's lip line. */
export const FOX_MOUTH_MARKUP = [L.interior, R.interior, L.lower, R.lower, L.upper, R.upper].join('');
