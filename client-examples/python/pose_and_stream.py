#!/usr/bin/python3
"""pose_and_stream.py [HOST [HTTP_PORT [FRAMES]]]

Talks to striderd over its WebSocket (ws://HOST:HTTP_PORT/ws, default 127.0.0.1:7601) with Debian's
python3-websockets: asks for an IK solve of the Little's left arm and prints the joint rotations,
then reads FRAMES frames (default 30) of a stream of two walking characters and prints each frame's
sequence number, time and the characters' root positions. Exits 1 on a refused request.
"""

import asyncio
import json
import sys

import websockets


async def call(ws, request):
    """Sends a request; its reply's result, or SystemExit with the server's error."""
    await ws.send(json.dumps(request))
    while True:
        message = json.loads(await ws.recv())
        if message.get("id") == request["id"]:
            if not message["ok"]:
                error = message["error"]
                raise SystemExit(f"pose_and_stream: {request['op']} refused: {error['code']}: {error['message']}")
            return message["result"]


async def main(host, port, frames):
    async with websockets.connect(f"ws://{host}:{port}/ws", max_size=None) as ws:
        solution = (await call(ws, {"id": 1, "op": "ik.solve", "humanoid": "Little", "chain": "left_arm",
                                    "goal": {"kind": "position", "position": [1.1, 5.8, 1.4]}}))["solution"]
        print(f"ik.solve: reached {solution['reached']}, residual {solution['residual']:.3g}")
        for joint, rotation in solution["rotations"].items():
            print(f"  {joint:12} [{', '.join(f'{c:.6f}' for c in rotation)}]")

        started = await call(ws, {"id": 2, "op": "gait.stream", "fps": 30, "frames": frames, "characters": [
            {"humanoid": "Little"},
            {"humanoid": "Little", "start": [3, 0], "gait": {"velocity": 4}}]})
        print(f"stream {started['stream']}: {len(started['characters'])} characters at {started['fps']:g} fps")
        while True:
            event = json.loads(await ws.recv())
            if event.get("event") == "frame":
                roots = " ".join(f"[{c['root'][0]:.3f}, {c['root'][1]:.3f}, {c['root'][2]:.3f}]" for c in event["characters"])
                print(f"frame {event['seq']} at {event['time']:.3f} s: {roots}")
            elif event.get("event") == "stream.closed":
                print(f"stream closed: {event['reason']}, {event['frames_sent']} sent, {event['frames_dropped']} dropped")
                return


if __name__ == "__main__":
    arguments = sys.argv[1:]
    asyncio.run(main(arguments[0] if arguments else "127.0.0.1", int(arguments[1]) if len(arguments) > 1 else 7601,
                     int(arguments[2]) if len(arguments) > 2 else 30))
