/**
 * "Pip", a round orange fox in a teal scarf. Original artwork; see art/types.ts for the frames
 * each piece is drawn in (eyes and brows are the screen-left ones; the right copies are mirrored).
 *
 * The ears and nose carry data-rig-part markers and FOX_FACE exports the numbers the artwork is
 * drawn from, so the continuous rig (../continuous/) deforms the same shapes it computes landmarks
 * on. Neither changes what the swap-driven renderer draws.
 */
import type { ArtworkDef, CutoutArt, EyeArtworkDef, PoseArtworkDef } from './types';

export const FOX_COLOURS = {
  fur: '#F08A3C',
  lid: '#DE7430',
  line: '#4A2616',
  cream: '#FFF4E2',
  earIn: '#F9C2A0',
  nose: '#3A211A',
  pupil: '#2A1A14',
  white: '#FFFFFF',
  mouthIn: '#7A2333',
  tongue: '#FF8A9B',
  blush: '#FF8FA3',
  scarf: '#2FA39A',
  scarfDark: '#1F7A73',
  tear: '#7CC8F2',
  anger: '#E5383B',
  gloom: '#6C8F3F',
} as const;
const C = FOX_COLOURS;

const stroke = (w: number) => `stroke="${C.line}" stroke-width="${w}" stroke-linecap="round" stroke-linejoin="round"`;

/** Shapes of the neutral face parts that the continuous rig deforms and puts landmarks on. */
export const FOX_FACE = {
  /** The 'open' eye: a white ellipse of these radii, eye-local, centred on the layout's eye anchor. */
  eyeRx: 19,
  eyeRy: 23,
  /** The 'neutral' brow: one quadratic curve, brow-local, outer end at -x, inner end (towards the nose) at +x. */
  brow: { outer: [-20, 4], control: [0, -6], inner: [20, 2], width: 7 },
  /** Nose in absolute coordinates: wing tips and the bottom point of the dark nose pad. */
  nose: { wingScreenLeftX: 185, wingScreenRightX: 215, wingY: 216, bottomX: 200, bottomY: 233 },
  /** Each ear turns about this point on its base, hidden inside the skull (screen-left ear; the other mirrors about x = 200). */
  earPivot: [136, 122],
  /** The bridge between the eyes, on the skull. */
  bridge: [200, 178],
} as const;

// Eyes: a white almond clipped so the lid (skin-coloured, scaled from its top edge) never spills.
const EYE_RX = FOX_FACE.eyeRx;
const EYE_RY = FOX_FACE.eyeRy;

/** An open-style eye: white, gaze-driven pupil, optional fixed lid shape, live lid and lash line. */
function liveEye(opts: { rx?: number; ry?: number; pupilR?: number; fixedLid?: string; fixedLash?: string }): string {
  const rx = opts.rx ?? EYE_RX;
  const ry = opts.ry ?? EYE_RY;
  const pr = opts.pupilR ?? 10;
  return `
  <clipPath id="__ID__clip"><ellipse cx="0" cy="0" rx="${rx}" ry="${ry}"/></clipPath>
  <g clip-path="url(#__ID__clip)">
    <ellipse cx="0" cy="0" rx="${rx}" ry="${ry}" fill="${C.white}"/>
    <g data-role="pupil" data-travel-x="${rx - pr - 2}" data-travel-y="${ry - pr - 4}">
      <ellipse cx="0" cy="1" rx="${pr}" ry="${pr * 1.15}" fill="${C.pupil}"/>
      <circle cx="${-pr * 0.35}" cy="${-pr * 0.45}" r="${pr * 0.36}" fill="${C.white}"/>
      <circle cx="${pr * 0.4}" cy="${pr * 0.45}" r="${pr * 0.15}" fill="${C.white}"/>
    </g>
    ${opts.fixedLid ? `<path d="${opts.fixedLid}" fill="${C.lid}"/>` : ''}
    ${opts.fixedLash ? `<path d="${opts.fixedLash}" fill="none" ${stroke(4)}/>` : ''}
    <rect data-role="lid" data-top="${-ry - 1}" x="${-rx - 2}" y="${-ry - 1}" width="${2 * rx + 4}" height="${2 * ry + 2}" fill="${C.lid}"/>
    <line data-role="lash" data-height="${2 * ry + 2}" x1="${-rx - 2}" y1="${-ry - 1}" x2="${rx + 2}" y2="${-ry - 1}" ${stroke(4)}/>
  </g>
  <ellipse cx="0" cy="0" rx="${rx}" ry="${ry}" fill="none" ${stroke(4)}/>
  <path d="M${-rx + 2} ${-ry + 8} L${-rx - 6} ${-ry + 2}" fill="none" ${stroke(3.5)}/>`;
}

const EYES: EyeArtworkDef[] = [
  { id: 'open', label: 'Open', blinks: true, svg: liveEye({}) },
  { id: 'wide', label: 'Wide', blinks: true, svg: liveEye({ rx: 21, ry: 26, pupilR: 7 }) },
  {
    id: 'half', label: 'Half-closed', blinks: true,
    svg: liveEye({ fixedLid: 'M-24 -26 L24 -26 L24 -1 L-24 -1 Z', fixedLash: 'M-24 -1 L24 -1' }),
  },
  {
    // Inner corner (+x, towards the nose) pulled down: a glare.
    id: 'narrow', label: 'Narrowed (angry)', blinks: true,
    svg: liveEye({ fixedLid: 'M-24 -26 L24 -26 L24 2 L-24 -12 Z', fixedLash: 'M-24 -12 L24 2' }),
  },
  {
    // Outer corner drooping: a sad, heavy lid.
    id: 'sad', label: 'Droopy (sad)', blinks: true,
    svg: liveEye({ fixedLid: 'M-24 -26 L24 -26 L24 -14 L-24 -2 Z', fixedLash: 'M-24 -2 L24 -14' }),
  },
  {
    id: 'closed', label: 'Closed',
    svg: `<path d="M-20 0 Q0 14 20 0" fill="none" ${stroke(5)}/><path d="M-18 3 L-25 8" fill="none" ${stroke(3.5)}/>`,
  },
  {
    id: 'happy', label: 'Happy arcs',
    svg: `<path d="M-20 6 Q0 -18 20 6" fill="none" ${stroke(5.5)}/>`,
  },
  {
    // A ">" squeezed shut, pointing at the nose.
    id: 'squeeze', label: 'Squeezed shut',
    svg: `<path d="M-16 -11 L14 0 L-16 11" fill="none" ${stroke(5.5)}/>`,
  },
];

// Brows: drawn for the screen-left brow, inner end at +x.
const brow = (d: string) => `<path d="${d}" fill="none" stroke="${C.line}" stroke-width="7" stroke-linecap="round"/>`;
const B = FOX_FACE.brow;
const BROWS: ArtworkDef[] = [
  { id: 'neutral', label: 'Neutral', svg: brow(`M${B.outer.join(' ')} Q${B.control.join(' ')} ${B.inner.join(' ')}`) },
  { id: 'raised', label: 'Raised', svg: brow('M-20 6 Q-2 -14 20 0') },
  { id: 'lowered', label: 'Lowered (angry)', svg: brow('M-20 -6 Q2 -4 20 10') },
  { id: 'worried', label: 'Worried (sad)', svg: brow('M-20 8 Q2 4 20 -8') },
];

/** An open mouth whose interior scales with jawOpen from `minScale` (origin = upper lip line). */
function openMouth(halfWidth: number, depth: number, minScale: number, extra = ''): string {
  const w = halfWidth;
  return `<g data-role="mouth-open" data-min-scale="${minScale}">
    <path d="M${-w} 0 Q0 -6 ${w} 0 Q${w * 0.85} ${depth} 0 ${depth} Q${-w * 0.85} ${depth} ${-w} 0 Z" fill="${C.mouthIn}" ${stroke(4)}/>
    <ellipse cx="0" cy="${depth * 0.78}" rx="${w * 0.5}" ry="${depth * 0.18}" fill="${C.tongue}"/>
    ${extra}
  </g>`;
}

const line = (d: string, w = 4.5) => `<path d="${d}" fill="none" ${stroke(w)}/>`;
const MOUTHS: ArtworkDef[] = [
  { id: 'closed', label: 'Closed', svg: line('M-20 -2 Q-10 8 0 0 Q10 8 20 -2') },
  { id: 'smile', label: 'Smile', svg: line('M-30 -8 Q-15 14 0 2 Q15 14 30 -8') },
  {
    id: 'grin', label: 'Open grin',
    svg: `<g data-role="mouth-open" data-min-scale="0.75">
      <path d="M-30 -4 Q0 6 30 -4 Q24 34 0 36 Q-24 34 -30 -4 Z" fill="${C.mouthIn}" ${stroke(4)}/>
      <path d="M-22 25 Q0 16 22 25 Q14 35 0 35 Q-14 35 -22 25 Z" fill="${C.tongue}"/>
      <path d="M-26 0 Q0 8 26 0 L24 6 Q0 13 -24 6 Z" fill="${C.white}"/>
    </g>`,
  },
  { id: 'open', label: 'Open', svg: openMouth(17, 30, 0.4) },
  { id: 'wide', label: 'Wide open', svg: openMouth(22, 46, 0.55) },
  {
    id: 'o', label: '"O"',
    svg: `<g data-role="mouth-open" data-min-scale="0.6"><ellipse cx="0" cy="14" rx="11" ry="15" fill="${C.mouthIn}" ${stroke(4)}/><ellipse cx="0" cy="22" rx="6" ry="4" fill="${C.tongue}"/></g>`,
  },
  {
    id: 'pucker', label: 'Pucker',
    svg: `<ellipse cx="0" cy="4" rx="6" ry="7" fill="${C.mouthIn}" ${stroke(4)}/>${line('M-12 -2 Q-9 4 -12 10', 3)}${line('M12 -2 Q9 4 12 10', 3)}`,
  },
  { id: 'frown', label: 'Frown', svg: line('M-22 12 Q0 -8 22 12') },
  {
    id: 'grimace', label: 'Grimace (teeth)',
    svg: `<g data-role="mouth-open" data-min-scale="0.8">
      <path d="M-28 0 Q0 -4 28 0 L25 20 Q0 24 -25 20 Z" fill="${C.white}" ${stroke(4)}/>
      ${line('M-27 10 Q0 13 27 10', 3)}${line('M-14 0 L-14 21', 3)}${line('M0 -1 L0 22', 3)}${line('M14 0 L14 21', 3)}
    </g>`,
  },
  {
    id: 'bleh', label: 'Bleh (tongue out)',
    svg: `${line('M-24 4 Q-12 -4 0 4 Q12 12 24 0')}<path d="M4 6 Q6 22 14 22 Q22 20 18 5" fill="${C.tongue}" ${stroke(3.5)}/>`,
  },
  { id: 'smirk', label: 'Smirk', svg: line('M-20 4 Q4 10 24 -8') },
];

const HEAD_CX = 200;
const POSES: PoseArtworkDef[] = [
  { id: 'neutral', label: 'Neutral', mouth: 'closed', eyes: 'open', brows: 'neutral', svg: '' },
  {
    id: 'joy', label: 'Joy', mouth: 'grin', eyes: 'happy', brows: 'raised',
    svg: `<ellipse cx="118" cy="226" rx="20" ry="11" fill="${C.blush}" opacity="0.75"/>
      <ellipse cx="282" cy="226" rx="20" ry="11" fill="${C.blush}" opacity="0.75"/>
      <path d="M330 120 l5 -12 l5 12 l12 5 l-12 5 l-5 12 l-5 -12 l-12 -5 Z" fill="#FFD43B" ${stroke(2.5)}/>`,
  },
  {
    id: 'anger', label: 'Anger', mouth: 'grimace', eyes: 'narrow', brows: 'lowered',
    svg: `<g transform="translate(262 96)" fill="none" stroke="${C.anger}" stroke-width="5" stroke-linecap="round">
        <path d="M-14 -4 Q-6 -6 -4 -14"/><path d="M4 -14 Q6 -6 14 -4"/><path d="M14 4 Q6 6 4 14"/><path d="M-4 14 Q-6 6 -14 4"/>
      </g>
      <path d="M112 214 l16 4 M110 226 l16 2 M272 218 l16 -4 M274 228 l16 -2" stroke="${C.anger}" stroke-width="4" stroke-linecap="round" opacity="0.8"/>`,
  },
  {
    id: 'disgust', label: 'Disgust', mouth: 'bleh', eyes: 'half', brows: 'lowered',
    svg: `<g stroke="${C.gloom}" stroke-width="4" stroke-linecap="round" opacity="0.7" fill="none">
        <path d="M168 86 q4 10 0 20 q-4 10 0 20"/><path d="M200 80 q4 10 0 20 q-4 10 0 20"/><path d="M232 86 q4 10 0 20 q-4 10 0 20"/>
      </g>`,
  },
  {
    id: 'fear', label: 'Fear', mouth: 'grimace', eyes: 'wide', brows: 'worried',
    svg: `<path d="M304 104 Q318 128 318 138 A14 14 0 0 1 290 138 Q290 128 304 104 Z" fill="${C.tear}" ${stroke(3)}/>
      <ellipse cx="298" cy="136" rx="3" ry="5" fill="${C.white}"/>
      <g stroke="#5B6BBF" stroke-width="4" stroke-linecap="round" opacity="0.6"><path d="M170 84 L170 112"/><path d="M186 80 L186 112"/><path d="M202 78 L202 112"/><path d="M218 80 L218 112"/><path d="M234 84 L234 112"/></g>`,
  },
  {
    id: 'sadness', label: 'Sadness', mouth: 'frown', eyes: 'sad', brows: 'worried',
    svg: `<path d="M140 212 Q148 228 148 234 A8 8 0 0 1 132 234 Q132 228 140 212 Z" fill="${C.tear}" ${stroke(2.5)}/>
      <ellipse cx="118" cy="228" rx="18" ry="9" fill="#9DB8E8" opacity="0.45"/><ellipse cx="282" cy="228" rx="18" ry="9" fill="#9DB8E8" opacity="0.45"/>`,
  },
  {
    id: 'surprise', label: 'Surprise', mouth: 'o', eyes: 'wide', brows: 'raised',
    svg: `<g fill="none" ${stroke(4.5)}><path d="M70 70 L86 88"/><path d="M60 100 L80 106"/><path d="M330 70 L314 88"/><path d="M340 100 L320 106"/></g>`,
  },
];

/** Pip the fox. */
export const FOX_ART: CutoutArt = {
  id: 'fox',
  displayName: 'Pip the Fox',
  layout: {
    viewBoxWidth: 400,
    viewBoxHeight: 440,
    headPivotX: HEAD_CX,
    headPivotY: 292,
    headTravelPxPerFaceWidth: 150,
    bodyFollowX: 0.75,
    bodyFollowY: 0.9,
    parallaxPx: 26,
    eyeLeftX: 150,
    eyeRightX: 250,
    eyeY: 184,
    browLeftX: 148,
    browRightX: 252,
    browY: 140,
    browTravelPx: 12,
    mouthX: HEAD_CX,
    mouthY: 250,
    mouthShiftPx: 14,
  },
  body: `
    <path d="M282 420 C352 416 384 350 356 292 C352 330 326 352 290 362 Z" fill="${C.fur}" ${stroke(5)}/>
    <path d="M356 292 C372 318 370 342 352 360 C346 338 348 314 356 292 Z" fill="${C.cream}" ${stroke(4)}/>
    <path d="M172 230 L228 230 L234 330 L166 330 Z" fill="${C.fur}"/>
    <path d="M112 440 C108 372 140 318 200 316 C260 318 292 372 288 440 Z" fill="${C.fur}" ${stroke(5)}/>
    <path d="M162 440 C160 392 178 352 200 350 C222 352 240 392 238 440 Z" fill="${C.cream}"/>
    <path d="M128 316 Q200 348 272 316 L276 338 Q200 374 124 338 Z" fill="${C.scarf}" ${stroke(4)}/>
    <path d="M232 346 L258 408 L236 414 L218 352 Z" fill="${C.scarfDark}" ${stroke(4)}/>`,
  back: `
    <g data-rig-part="EarScreenLeft">
      <path d="M96 150 L82 36 L176 94 Z" fill="${C.fur}" ${stroke(5)}/>
      <path d="M106 128 L98 62 L154 98 Z" fill="${C.earIn}"/>
    </g>
    <g data-rig-part="EarScreenRight">
      <path d="M304 150 L318 36 L224 94 Z" fill="${C.fur}" ${stroke(5)}/>
      <path d="M294 128 L302 62 L246 98 Z" fill="${C.earIn}"/>
    </g>`,
  skull: `
    <path d="M200 72 C292 72 332 130 332 194 C332 228 318 252 302 264 L324 280 L282 284 C262 302 232 310 200 310 C168 310 138 302 118 284 L76 280 L98 264 C82 252 68 228 68 194 C68 130 108 72 200 72 Z" fill="${C.fur}" ${stroke(5)}/>
    <path d="M200 190 C238 190 262 214 272 244 C280 274 242 304 200 304 C158 304 120 274 128 244 C138 214 162 190 200 190 Z" fill="${C.cream}"/>
    <path d="M190 80 Q200 100 210 80" fill="none" stroke="${C.lid}" stroke-width="5" stroke-linecap="round"/>`,
  nose: `<g data-rig-part="Nose">
    <path d="M185 216 Q200 207 215 216 Q209 231 200 233 Q191 231 185 216 Z" fill="${C.nose}" ${stroke(3)}/>
    <ellipse cx="194" cy="216" rx="4" ry="2.5" fill="#FFFFFF" opacity="0.7"/>
    <path d="M200 233 L200 248" fill="none" ${stroke(4)}/>
  </g>`,
  mouth: MOUTHS,
  eyes: EYES,
  brows: BROWS,
  poses: POSES,
};
