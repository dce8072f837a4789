/**
 * "Bolt", a mint-green tin robot with lens eyes, shutter lids and a speaker-grille mouth. Original
 * artwork; see art/types.ts for the frames each piece is drawn in.
 */
import type { ArtworkDef, CutoutArt, EyeArtworkDef, PoseArtworkDef } from './types';

const C = {
  head: '#7EC8C9',
  headDark: '#5AAFB0',
  line: '#23395B',
  plate: '#E8F1F2',
  bezel: '#B8C4CC',
  lens: '#FFFDF2',
  iris: '#1E90C8',
  core: '#0B1F33',
  shutter: '#5E7C8A',
  bolt: '#F4B942',
  bulb: '#FF6B6B',
  glow: '#6FF2FF',
  body: '#8FB8DE',
  mouthIn: '#16253D',
  cheek: '#FF8FB1',
  tear: '#7CC8F2',
  anger: '#E5383B',
  gloom: '#5E9E4A',
  white: '#FFFFFF',
} as const;

const stroke = (w: number) => `stroke="${C.line}" stroke-width="${w}" stroke-linecap="round" stroke-linejoin="round"`;
const BEZEL = `<circle cx="0" cy="0" r="27" fill="${C.bezel}" ${stroke(4)}/>`;
const LENS_R = 20;

/** A live lens eye: gaze-driven iris, optional fixed shutter shape, and a shutter lid that follows eye openness. */
function lensEye(opts: { lensR?: number; irisR?: number; fixedLid?: string; fixedLash?: string }): string {
  const r = opts.lensR ?? LENS_R;
  const ir = opts.irisR ?? 10;
  return `${BEZEL}
  <clipPath id="__ID__clip"><circle cx="0" cy="0" r="${r}"/></clipPath>
  <g clip-path="url(#__ID__clip)">
    <circle cx="0" cy="0" r="${r}" fill="${C.lens}"/>
    <g data-role="pupil" data-travel-x="${r - ir - 2}" data-travel-y="${r - ir - 2}">
      <circle cx="0" cy="0" r="${ir}" fill="${C.iris}"/>
      <circle cx="0" cy="0" r="${ir * 0.5}" fill="${C.core}"/>
      <circle cx="${-ir * 0.35}" cy="${-ir * 0.4}" r="${ir * 0.25}" fill="${C.white}"/>
    </g>
    ${opts.fixedLid ? `<path d="${opts.fixedLid}" fill="${C.shutter}"/>` : ''}
    ${opts.fixedLash ? `<path d="${opts.fixedLash}" fill="none" ${stroke(3)}/>` : ''}
    <rect data-role="lid" data-top="${-r - 1}" x="${-r - 2}" y="${-r - 1}" width="${2 * r + 4}" height="${2 * r + 2}" fill="${C.shutter}"/>
    <line data-role="lash" data-height="${2 * r + 2}" x1="${-r - 2}" y1="${-r - 1}" x2="${r + 2}" y2="${-r - 1}" ${stroke(3)}/>
  </g>
  <circle cx="0" cy="0" r="${r}" fill="none" ${stroke(3)}/>`;
}

const darkLens = (glowPath: string) =>
  `${BEZEL}<circle cx="0" cy="0" r="${LENS_R}" fill="${C.mouthIn}" ${stroke(3)}/><path d="${glowPath}" fill="none" stroke="${C.glow}" stroke-width="4.5" stroke-linecap="round" stroke-linejoin="round"/>`;

const EYES: EyeArtworkDef[] = [
  { id: 'open', label: 'Open', blinks: true, svg: lensEye({}) },
  { id: 'wide', label: 'Wide', blinks: true, svg: lensEye({ lensR: 23, irisR: 7 }) },
  { id: 'half', label: 'Half-closed', blinks: true, svg: lensEye({ fixedLid: 'M-24 -24 L24 -24 L24 0 L-24 0 Z', fixedLash: 'M-24 0 L24 0' }) },
  { id: 'narrow', label: 'Narrowed (angry)', blinks: true, svg: lensEye({ fixedLid: 'M-24 -24 L24 -24 L24 4 L-24 -12 Z', fixedLash: 'M-24 -12 L24 4' }) },
  { id: 'sad', label: 'Droopy (sad)', blinks: true, svg: lensEye({ fixedLid: 'M-24 -24 L24 -24 L24 -12 L-24 2 Z', fixedLash: 'M-24 2 L24 -12' }) },
  {
    id: 'closed', label: 'Closed (shutter down)',
    svg: `${BEZEL}<circle cx="0" cy="0" r="${LENS_R}" fill="${C.shutter}" ${stroke(3)}/><path d="M-20 0 L20 0" fill="none" ${stroke(3.5)}/>`,
  },
  { id: 'happy', label: 'Happy arcs (LED)', svg: darkLens('M-11 5 L0 -6 L11 5') },
  { id: 'squeeze', label: 'Squeezed shut (LED)', svg: darkLens('M-9 -9 L8 0 L-9 9') },
];

// Brows: steel bars, drawn for the screen-left brow (inner end at +x).
const bar = (transform = '') => `<rect x="-22" y="-5" width="44" height="10" rx="5" fill="${C.line}"${transform ? ` transform="${transform}"` : ''}/>`;
const BROWS: ArtworkDef[] = [
  { id: 'neutral', label: 'Neutral', svg: bar() },
  { id: 'raised', label: 'Raised', svg: `<path d="M-21 4 Q0 -10 21 4" fill="none" stroke="${C.line}" stroke-width="10" stroke-linecap="round"/>` },
  { id: 'lowered', label: 'Lowered (angry)', svg: bar('rotate(17)') },
  { id: 'worried', label: 'Worried (sad)', svg: bar('rotate(-17)') },
];

const grille = (xs: number[], y0: number, y1: number) =>
  xs.map((x) => `<path d="M${x} ${y0} L${x} ${y1}" stroke="#4C6A8A" stroke-width="2.5" stroke-linecap="round"/>`).join('');

/** Speaker mouth that opens with the jaw: interior scales (origin = upper lip) and the chin plate slides down. */
function jawMouth(halfWidth: number, depth: number, travel: number, minScale: number): string {
  const w = halfWidth;
  return `<g data-role="mouth-open" data-min-scale="${minScale}">
      <rect x="${-w}" y="-6" width="${2 * w}" height="${depth}" rx="9" fill="${C.mouthIn}" ${stroke(3)}/>
      <path d="M${-w * 0.55} ${depth * 0.62} L${w * 0.55} ${depth * 0.62}" stroke="${C.glow}" stroke-width="3" stroke-linecap="round"/>
    </g>
    <rect x="${-w - 5}" y="-11" width="${2 * w + 10}" height="9" rx="4.5" fill="${C.bezel}" ${stroke(3)}/>
    <g data-role="jaw" data-travel="${travel}"><rect x="${-w - 5}" y="3" width="${2 * w + 10}" height="9" rx="4.5" fill="${C.bezel}" ${stroke(3)}/></g>`;
}

const line = (d: string, w = 6) => `<path d="${d}" fill="none" ${stroke(w)}/>`;
const MOUTHS: ArtworkDef[] = [
  {
    id: 'closed', label: 'Closed',
    svg: `<rect x="-32" y="-7" width="64" height="14" rx="7" fill="${C.mouthIn}" ${stroke(3)}/>${grille([-20, -10, 0, 10, 20], -3, 3)}`,
  },
  {
    id: 'smile', label: 'Smile',
    svg: `<path d="M-34 -8 Q0 10 34 -8 Q0 28 -34 -8 Z" fill="${C.mouthIn}" ${stroke(3)}/><path d="M-16 6 Q0 12 16 6" fill="none" stroke="${C.glow}" stroke-width="3" stroke-linecap="round"/>`,
  },
  {
    id: 'grin', label: 'Open grin',
    svg: `<g data-role="mouth-open" data-min-scale="0.75">
      <path d="M-34 -6 L34 -6 Q30 32 0 34 Q-30 32 -34 -6 Z" fill="${C.mouthIn}" ${stroke(3)}/>
      <rect x="-29" y="-5" width="58" height="8" fill="${C.white}"/>${grille([-17, -6, 6, 17], -5, 3)}
      <path d="M-16 20 Q0 27 16 20" fill="none" stroke="${C.glow}" stroke-width="3.5" stroke-linecap="round"/>
    </g>`,
  },
  { id: 'open', label: 'Open', svg: jawMouth(26, 34, 26, 0.35) },
  { id: 'wide', label: 'Wide open', svg: jawMouth(30, 50, 32, 0.5) },
  {
    id: 'o', label: '"O" (speaker)',
    svg: `<g data-role="mouth-open" data-min-scale="0.6"><circle cx="0" cy="12" r="15" fill="${C.mouthIn}" ${stroke(3)}/><circle cx="0" cy="12" r="7" fill="none" stroke="${C.glow}" stroke-width="2.5"/></g>`,
  },
  {
    id: 'pucker', label: 'Pucker',
    svg: `<circle cx="0" cy="2" r="8" fill="${C.mouthIn}" ${stroke(3)}/><circle cx="0" cy="2" r="13" fill="none" stroke="${C.bezel}" stroke-width="3"/>`,
  },
  {
    id: 'frown', label: 'Frown',
    svg: `<path d="M-32 12 Q0 -14 32 12 Q0 0 -32 12 Z" fill="${C.mouthIn}" ${stroke(3)}/>`,
  },
  {
    id: 'grimace', label: 'Grimace (teeth)',
    svg: `<g data-role="mouth-open" data-min-scale="0.85">
      <rect x="-32" y="-6" width="64" height="24" rx="5" fill="${C.white}" ${stroke(3.5)}/>
      <path d="M-32 6 L32 6" ${stroke(2.5)}/>${[-20, -8, 4, 16].map((x) => `<path d="M${x + 2} -6 L${x + 2} 18" ${stroke(2.5)}/>`).join('')}
    </g>`,
  },
  { id: 'glitch', label: 'Glitch (zigzag)', svg: line('M-30 2 L-20 -6 L-10 6 L0 -6 L10 6 L20 -6 L30 2', 5) },
  { id: 'smirk', label: 'Smirk', svg: line('M-26 4 Q6 10 28 -8') },
];

const puff = (x: number, y: number) =>
  `<g fill="#F1F4F6" ${stroke(3)}><circle cx="${x}" cy="${y}" r="11"/><circle cx="${x + 12}" cy="${y - 8}" r="9"/><circle cx="${x - 11}" cy="${y - 9}" r="8"/></g>`;

const POSES: PoseArtworkDef[] = [
  { id: 'neutral', label: 'Neutral', mouth: 'closed', eyes: 'open', brows: 'neutral', svg: '' },
  {
    id: 'joy', label: 'Joy', mouth: 'grin', eyes: 'happy', brows: 'raised',
    svg: `<rect x="108" y="218" width="32" height="14" rx="7" fill="${C.cheek}" opacity="0.85"/>
      <rect x="260" y="218" width="32" height="14" rx="7" fill="${C.cheek}" opacity="0.85"/>
      <path d="M236 22 l4 -10 l4 10 l10 4 l-10 4 l-4 10 l-4 -10 l-10 -4 Z" fill="${C.bolt}" ${stroke(2.5)}/>`,
  },
  {
    id: 'anger', label: 'Anger', mouth: 'grimace', eyes: 'narrow', brows: 'lowered',
    svg: `${puff(70, 74)}${puff(330, 74)}
      <g transform="translate(266 96)" fill="none" stroke="${C.anger}" stroke-width="5" stroke-linecap="round">
        <path d="M-12 -3 Q-5 -5 -3 -12"/><path d="M3 -12 Q5 -5 12 -3"/><path d="M12 3 Q5 5 3 12"/><path d="M-3 12 Q-5 5 -12 3"/>
      </g>`,
  },
  {
    id: 'disgust', label: 'Disgust', mouth: 'glitch', eyes: 'half', brows: 'lowered',
    svg: `<g stroke="${C.gloom}" stroke-width="4" stroke-linecap="round" opacity="0.75" fill="none">
        <path d="M170 78 q4 8 0 16 q-4 8 0 16"/><path d="M200 76 q4 8 0 16 q-4 8 0 16"/><path d="M230 78 q4 8 0 16 q-4 8 0 16"/>
      </g>
      <rect x="108" y="218" width="32" height="14" rx="7" fill="#A8D672" opacity="0.7"/><rect x="260" y="218" width="32" height="14" rx="7" fill="#A8D672" opacity="0.7"/>`,
  },
  {
    id: 'fear', label: 'Fear', mouth: 'grimace', eyes: 'wide', brows: 'worried',
    svg: `<path d="M312 98 Q326 122 326 132 A14 14 0 0 1 298 132 Q298 122 312 98 Z" fill="${C.tear}" ${stroke(3)}/>
      <ellipse cx="306" cy="130" rx="3" ry="5" fill="${C.white}"/>
      <g stroke="#5B6BBF" stroke-width="4" stroke-linecap="round" opacity="0.6"><path d="M168 80 L168 106"/><path d="M184 78 L184 106"/><path d="M200 76 L200 106"/><path d="M216 78 L216 106"/><path d="M232 80 L232 106"/></g>`,
  },
  {
    id: 'sadness', label: 'Sadness', mouth: 'frown', eyes: 'sad', brows: 'worried',
    svg: `<path d="M140 212 Q148 228 148 234 A8 8 0 0 1 132 234 Q132 228 140 212 Z" fill="${C.tear}" ${stroke(2.5)}/>
      <path d="M262 210 Q270 226 270 232 A8 8 0 0 1 254 232 Q254 226 262 210 Z" fill="${C.tear}" ${stroke(2.5)}/>`,
  },
  {
    id: 'surprise', label: 'Surprise', mouth: 'o', eyes: 'wide', brows: 'raised',
    svg: `<g fill="none" stroke="${C.bolt}" stroke-width="4.5" stroke-linecap="round" stroke-linejoin="round">
        <path d="M172 34 L162 26 L170 20 L158 12"/><path d="M228 34 L238 26 L230 20 L242 12"/>
      </g>
      <g fill="none" ${stroke(4.5)}><path d="M58 96 L40 88"/><path d="M56 118 L36 118"/><path d="M342 96 L360 88"/><path d="M344 118 L364 118"/></g>`,
  },
];

/** Bolt the robot. */
export const ROBOT_ART: CutoutArt = {
  id: 'robot',
  displayName: 'Bolt the Robot',
  layout: {
    viewBoxWidth: 400,
    viewBoxHeight: 440,
    headPivotX: 200,
    headPivotY: 296,
    headTravelPxPerFaceWidth: 150,
    bodyFollowX: 0.75,
    bodyFollowY: 0.9,
    parallaxPx: 18,
    eyeLeftX: 152,
    eyeRightX: 248,
    eyeY: 180,
    browLeftX: 152,
    browRightX: 248,
    browY: 134,
    browTravelPx: 10,
    mouthX: 200,
    mouthY: 240,
    mouthShiftPx: 12,
  },
  body: `
    <rect x="176" y="240" width="48" height="90" fill="${C.bezel}" ${stroke(4)}/>
    <path d="M176 302 L224 302 M176 314 L224 314" ${stroke(3)}/>
    <rect x="108" y="320" width="184" height="150" rx="30" fill="${C.body}" ${stroke(5)}/>
    <rect x="150" y="348" width="100" height="62" rx="12" fill="${C.plate}" ${stroke(4)}/>
    <path d="M200 392 C184 380 180 368 190 363 C196 360 200 366 200 369 C200 366 204 360 210 363 C220 368 216 380 200 392 Z" fill="${C.bulb}" ${stroke(3)}/>
    <circle cx="128" cy="340" r="6" fill="${C.bolt}" ${stroke(3)}/><circle cx="272" cy="340" r="6" fill="${C.bolt}" ${stroke(3)}/>`,
  back: `
    <path d="M200 74 L200 38" ${stroke(5)}/>
    <circle cx="200" cy="28" r="11" fill="${C.bulb}" ${stroke(4)}/><circle cx="196" cy="24" r="3.5" fill="${C.white}" opacity="0.8"/>
    <rect x="56" y="148" width="30" height="76" rx="10" fill="${C.bolt}" ${stroke(4)}/>
    <rect x="314" y="148" width="30" height="76" rx="10" fill="${C.bolt}" ${stroke(4)}/>`,
  skull: `
    <rect x="80" y="70" width="240" height="222" rx="40" fill="${C.head}" ${stroke(5)}/>
    <path d="M120 74 L120 112 M280 74 L280 112" stroke="${C.headDark}" stroke-width="4" stroke-linecap="round"/>
    <rect x="100" y="116" width="200" height="158" rx="28" fill="${C.plate}" ${stroke(4)}/>
    <circle cx="100" cy="92" r="4.5" fill="${C.headDark}"/><circle cx="300" cy="92" r="4.5" fill="${C.headDark}"/>
    <circle cx="100" cy="284" r="4" fill="${C.headDark}"/><circle cx="300" cy="284" r="4" fill="${C.headDark}"/>`,
  nose: `<circle cx="200" cy="210" r="7" fill="${C.bolt}" ${stroke(3)}/><path d="M196 210 L204 210" ${stroke(2.5)}/>`,
  mouth: MOUTHS,
  eyes: EYES,
  brows: BROWS,
  poses: POSES,
};
