/**
 * The retarget packs setup copies from models/characters/ (written by
 * `python -m training.characters.ship`; docs/formats/retarget-pack.md): sha256 by file name, the
 * values models/characters/SHA256SUMS lists (characterPacks.test.ts fails when they drift).
 */
export const RETARGET_CHARACTERS = ['pip', 'grumbold', 'fennick'] as const;

export const CHARACTER_PACK_FILES = {
  'fennick.pack.bin': 'b5b6e1650b034bf4eb29a11e3beb7cf61aeaca16fc5fabade7cb4df4e120be05',
  'fennick.pack.json': 'e65ec2385b6aeede3a0ed717797234bf6def68c2944c7e04c1b15079a45cdb8f',
  'grumbold.pack.bin': 'a5b35918d9d35cc663f66b7ccf4a11db3c7e53fdb03d7940af1031bfe30d4162',
  'grumbold.pack.json': 'dab043b7cf6d15c6208138f54c0d8639cad394b4ca29742a949fbe78fe69f8b4',
  'pip.pack.bin': '4e088b38e2f81e4c775cf9cf3fd6c82dcac28017a80f59a0b45d37b4ae922743',
  'pip.pack.json': '2dd6b5871e69b90eb7b627ca060b944d9087c829ea25d1ba790903c3f492bb11',
  'shared_expression.onnx': '38a58673e07b390c8e600616bb1c202af73f2ffcfaf0b25234cb218ff5b7aed5',
} as const satisfies Record<string, string>;
