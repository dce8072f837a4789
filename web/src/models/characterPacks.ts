/**
 * The retarget packs setup copies from models/characters/ (written by
 * `python -m training.characters.ship`; docs/formats/retarget-pack.md): sha256 by file name, the
 * values models/characters/SHA256SUMS lists (characterPacks.test.ts fails when they drift).
 */
export const RETARGET_CHARACTERS = ['pip', 'grumbold', 'fennick'] as const;

export const CHARACTER_PACK_FILES = {
  'fennick.pack.bin': 'fabc54e10ba5b0cdf4cfe4bd93cdd3c52bed3d4269ce77052922ec00453672fb',
  'fennick.pack.json': 'c432058d89bdad24e2fc8f048eb86c54fbdbc47f6c465ff294f3f38f3df446a0',
  'grumbold.pack.bin': 'd446f6c4ac26b6d273710034a8a9ca9ab244f7da02f72d5cafc29f147293f0f2',
  'grumbold.pack.json': '1e95c5c346e80837d46e7176a431ff237dbb4eb17b076f5998807a7c907edba0',
  'pip.pack.bin': 'ee09f882824e02ad4c8a066a92e7a1df64bb29dca4ea41b46ac5db2796d6114c',
  'pip.pack.json': 'e9b1a2359a916674196ccc6975aa5a1e76c9e3a3b8f16396ccf91395087447b3',
  'shared_expression.onnx': 'ff13b8d2e5c9d83a96ec0d10d2ad887a458dbd8852cc2b394829f52fb301a4b3',
} as const satisfies Record<string, string>;
