import { describe, expect, it } from 'vitest';
import { makeTestTake } from '../testTake';
import { LIVE_LINK_HEADER, liveLinkCsv, liveLinkTimecode } from './liveLinkCsv';

const EXPECTED_HEADER =
  'Timecode,BlendShapeCount,EyeBlinkLeft,EyeLookDownLeft,EyeLookInLeft,EyeLookOutLeft,EyeLookUpLeft,EyeSquintLeft,' +
  'EyeWideLeft,EyeBlinkRight,EyeLookDownRight,EyeLookInRight,EyeLookOutRight,EyeLookUpRight,EyeSquintRight,' +
  'EyeWideRight,JawForward,JawRight,JawLeft,JawOpen,MouthClose,MouthFunnel,MouthPucker,MouthRight,MouthLeft,' +
  'MouthSmileLeft,MouthSmileRight,MouthFrownLeft,MouthFrownRight,MouthDimpleLeft,MouthDimpleRight,MouthStretchLeft,' +
  'MouthStretchRight,MouthRollLower,MouthRollUpper,MouthShrugLower,MouthShrugUpper,MouthPressLeft,MouthPressRight,' +
  'MouthLowerDownLeft,MouthLowerDownRight,MouthUpperUpLeft,MouthUpperUpRight,BrowDownLeft,BrowDownRight,BrowInnerUp,' +
  'BrowOuterUpLeft,BrowOuterUpRight,CheekPuff,CheekSquintLeft,CheekSquintRight,NoseSneerLeft,NoseSneerRight,' +
  'TongueOut,HeadYaw,HeadPitch,HeadRoll,LeftEyeYaw,LeftEyePitch,LeftEyeRoll,RightEyeYaw,RightEyePitch,RightEyeRoll';

async function rows(take = makeTestTake({ frames: 75, fps: 30 }), start = 0) {
  const text = await liveLinkCsv(take, { startTimeOfDayMs: start });
  const lines = text.trimEnd().split('\n');
  const header = lines[0].split(',');
  const body = lines.slice(1).map((l) => l.split(','));
  const col = (row: string[], name: string) => Number(row[header.indexOf(name)]);
  return { text, lines, header, body, col };
}

describe('liveLinkCsv', () => {
  it("writes Live Link Face's header and one row per frame with 61 values each", async () => {
    const { lines, body } = await rows();
    expect(LIVE_LINK_HEADER).toBe(EXPECTED_HEADER);
    expect(lines[0]).toBe(EXPECTED_HEADER);
    expect(body).toHaveLength(75);
    for (const r of body) {
      expect(r).toHaveLength(63);
      expect(r[1]).toBe('61');
      for (const v of r.slice(2)) expect(Number.isFinite(Number(v))).toBe(true);
    }
  });

  it('carries the motion: jaw open at 1 s, smile in the joy half, head yaw in radians, eyes from eyeLook', async () => {
    const take = makeTestTake({ frames: 75, fps: 30 });
    const { body, col } = await rows(take);
    expect(col(body[0], 'JawOpen')).toBe(0);
    expect(col(body[30], 'JawOpen')).toBeCloseTo(1, 3);
    expect(col(body[10], 'MouthSmileLeft')).toBe(0);
    expect(col(body[70], 'MouthSmileLeft')).toBeCloseTo(0.7, 5);
    expect(col(body[30], 'HeadYaw')).toBeCloseTo(take.frames[30].headPose!.yawRad, 5);
    expect(col(body[20], 'HeadPitch')).toBeCloseTo(take.frames[20].headPose!.pitchRad, 5);
    expect(col(body[0], 'TongueOut')).toBe(0);
    // Frame 19 (0.633 s): gaze to the performer's right: the left eye looks in, the right eye out → both yaw negative.
    expect(col(body[19], 'LeftEyeYaw')).toBeLessThan(-0.1);
    expect(col(body[19], 'RightEyeYaw')).toBeLessThan(-0.1);
    expect(col(body[19], 'LeftEyeRoll')).toBe(0);
  });

  it('timecodes count frames at the take rate from the start time of day', async () => {
    const start = ((13 * 60 + 59) * 60 + 59) * 1000; // 13:59:59.000
    const { body } = await rows(makeTestTake({ frames: 75, fps: 30 }), start);
    expect(body[0][0]).toBe('13:59:59:00.000');
    expect(body[1][0]).toBe('13:59:59:00.990'); // tMs 33 (whole ms) = 0.99 of a frame at 30 fps
    expect(body[30][0]).toBe('14:00:00:00.000');
    expect(body[45][0]).toBe('14:00:00:15.000');
    expect(liveLinkTimecode(999.99, 30)).toBe('00:00:01:00.000');
    expect(liveLinkTimecode(86_400_000 + 500, 24)).toBe('00:00:00:12.000');
    expect(liveLinkTimecode(1_050, 29.97)).toBe('00:00:01:01.500');
  });

  it('frames without a face repeat the last values', async () => {
    const { body } = await rows(makeTestTake({ frames: 40, fps: 30, noFaceFrames: [31, 32] }));
    expect(body).toHaveLength(40);
    expect(body[31].slice(1)).toEqual(body[30].slice(1));
    expect(body[32].slice(1)).toEqual(body[30].slice(1));
    expect(body[33].slice(1)).not.toEqual(body[30].slice(1));
  });

  it('defaults the timecode to the take start in local time', async () => {
    const take = { ...makeTestTake({ frames: 2 }), createdAt: '2026-03-04T05:06:07.500Z' };
    const d = new Date(take.createdAt);
    const expected = liveLinkTimecode(((d.getHours() * 60 + d.getMinutes()) * 60 + d.getSeconds()) * 1000 + 500, 30);
    const text = await liveLinkCsv(take);
    expect(text.split('\n')[1].split(',')[0]).toBe(expected);
  });
});
