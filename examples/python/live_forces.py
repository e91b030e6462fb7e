#!/usr/bin/env python3
"""Live contact forces per sensor from a running graph's live view (every ContactSet
channel of the server), one line per message:

    PYTHONPATH=python /usr/bin/python3 examples/python/live_forces.py [ws://127.0.0.1:8765]

    0.244 s  /left_slip/contacts   sensor 0: 1 contact , total   0.512 N  [#3 0.512 N]

--every N prints every Nth message of each topic (default 25: 10 lines/s at 250 Hz);
--max-messages N exits after N messages; Ctrl-C exits.
"""

import argparse
import sys

import vtpipe


def line(topic, message, t0_ns):
    forces = [c.force_n for c in message.contacts]
    each = ", ".join(f"#{c.id} {c.force_n:.3f} N" for c in message.contacts)
    seconds = (message.header.stamp_ns - t0_ns) * 1e-9
    n = len(forces)
    return (f"{seconds:8.3f} s  {topic:<24} sensor {message.sensor_id}: {n} contact"
            f"{' ' if n == 1 else 's'}, total {sum(forces):7.3f} N  [{each}]")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("url", nargs="?", default="ws://127.0.0.1:8765")
    ap.add_argument("--every", type=int, default=25, help="print every Nth message a topic")
    ap.add_argument("--max-messages", type=int, default=0, help="exit after N (0: never)")
    ap.add_argument("--timeout-s", type=float, default=5.0, help="connect timeout")
    args = ap.parse_args()
    try:
        live = vtpipe.connect(args.url, topics=[], timeout_s=args.timeout_s)
    except vtpipe.ConnectError as e:
        sys.exit(f"live_forces: {e}")
    with live:
        topics = [c.topic for c in live.channels if c.schema_name == "vtp.v1.ContactSet"]
        if not topics:
            sys.exit(f"live_forces: {args.url} has no ContactSet channel (channels: "
                     f"{', '.join(c.topic for c in live.channels) or 'none'})")
        live.subscribe(topics)
        seen, t0_ns, received = {}, None, 0
        try:
            for topic, _, message in live:
                if isinstance(message, bytes):
                    continue  # did not decode
                t0_ns = message.header.stamp_ns if t0_ns is None else t0_ns
                seen[topic] = seen.get(topic, 0) + 1
                if (seen[topic] - 1) % max(args.every, 1) == 0:
                    print(line(topic, message, t0_ns), flush=True)
                received += 1
                if args.max_messages and received >= args.max_messages:
                    break
            else:
                print(f"live_forces: {live.closed_reason}", file=sys.stderr)
        except KeyboardInterrupt:
            pass


if __name__ == "__main__":
    main()
