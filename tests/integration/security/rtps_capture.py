#!/usr/bin/env python3
"""What a network capture shows of exo's DDS traffic: reads pcap files written by `tcpdump -w`
and says whether anything went over the wire in plain text.

  rtps_capture.py FILE.pcap... --expect protected|plaintext [--forbid STRING]... [--min-rtps N]

For every IPv4 UDP datagram (IP fragments are reassembled first) whose payload begins with
b"RTPS", walks the RTPS submessages and counts them per kind. Reports:
- plaintext DATA / DATA_FRAG submessages at the top level of a message, per writer entity id,
  apart from the two builtin writers DDS Security never protects (PLAINTEXT_BY_DESIGN below);
- the security submessages: SEC_BODY, SEC_PREFIX, SEC_POSTFIX (a protected submessage),
  SRTPS_PREFIX, SRTPS_POSTFIX (a protected message);
- for every --forbid STRING (its UTF-8 bytes: CDR serializes a string as a length, these bytes
  and a NUL, so the plain bytes find it in any CDR or parameter-list payload), in how many
  datagrams it occurs anywhere in the UDP payload, RTPS or not, and in which submessages.
Prints a JSON summary on stdout, the findings on stderr.

--expect protected: exit 0 if no plaintext DATA outside PLAINTEXT_BY_DESIGN and no forbidden
string was seen, at least --min-rtps RTPS messages were, and nothing is unreadable (a packet cut
short by the snap length, a datagram whose fragments did not all arrive): what was not read
cannot be said to be protected. Otherwise exit 1 with each finding.
--expect plaintext: the reverse, exit 0 only if plaintext DATA outside PLAINTEXT_BY_DESIGN and
every forbidden string were seen (and --min-rtps): the proof that this analyzer and the capture
it reads see plain text when it is there. Otherwise exit 1.
Exit 2: the input is not a classic pcap file, is truncated, or has a link type not handled here
(Ethernet 1, Linux cooked SLL 113 and SLL2 276); the message names the file.
"""
import argparse
import json
import struct
import sys

# Top-level RTPS submessage kinds (DDSI-RTPS 2.3, 9.4.5.1.1; DDS Security 1.1, 7.3.6-7.3.7).
SUBMESSAGE_KINDS = {
    0x01: "PAD", 0x06: "ACKNACK", 0x07: "HEARTBEAT", 0x08: "GAP", 0x09: "INFO_TS",
    0x0C: "INFO_SRC", 0x0D: "INFO_REPLY_IP4", 0x0E: "INFO_DST", 0x0F: "INFO_REPLY",
    0x12: "NACK_FRAG", 0x13: "HEARTBEAT_FRAG", 0x15: "DATA", 0x16: "DATA_FRAG",
    0x30: "SEC_BODY", 0x31: "SEC_PREFIX", 0x32: "SEC_POSTFIX", 0x33: "SRTPS_PREFIX",
    0x34: "SRTPS_POSTFIX",
}
DATA, DATA_FRAG = 0x15, 0x16
PAD, INFO_TS = 0x01, 0x09
SECURITY_KINDS = ("SEC_BODY", "SEC_PREFIX", "SEC_POSTFIX", "SRTPS_PREFIX", "SRTPS_POSTFIX")
RTPS_HEADER_SIZE = 20  # "RTPS", version (2), vendor id (2), GUID prefix (12)

# The writers whose DATA DDS Security leaves in plain text whatever the governance says.
# DDS Security 1.1: SPDP stays the unprotected discovery that bootstraps authentication
# (8.4.2.4: the participant's security attributes ride on it), and the authentication handshake
# goes over the BuiltinParticipantStatelessMessage writer (7.4.3), unprotected since no key
# exists yet. Fast DDS 2.9 marks exactly these two writers (PDPSimple's SPDP writer,
# SecurityManager's participant-stateless writer) as not supporting RTPS protection, so their
# messages are sent without SRTPS_PREFIX even with rtps_protection_kind ENCRYPT. Every other
# builtin writer is covered: SEDP (00 00 03 c2, 00 00 04 c2) and WLP (00 02 00 c2) go inside the
# protected RTPS message, their secure variants (ff 00 03 c2, ff 00 04 c2, ff 02 00 c2) and the
# volatile-message-secure writer that carries the keys (ff 02 02 c3) are submessage-protected,
# and the discovery server's reliable secure SPDP writer (ff 01 01 c2) is too. A plaintext DATA
# from any of them, or from a user writer, is a finding.
# Note: the handshake carries the identity certificate and the permissions document (signed, not
# encrypted: the c.id and c.perm properties, 9.3.2.5), so whatever those name is on the wire.
HANDSHAKE_WRITER = "000201c3"
PLAINTEXT_BY_DESIGN = {
    "000100c2": "SPDP participant writer",
    "000201c3": "participant stateless message writer (authentication handshake)",
}
BUILTIN_WRITERS = {
    "000002c2": "SEDP topic writer",
    "000003c2": "SEDP publications writer",
    "000004c2": "SEDP subscriptions writer",
    "000200c2": "WLP participant message writer",
    "000300c3": "type lookup request writer",
    "000301c3": "type lookup reply writer",
    "ff0003c2": "SEDP publications secure writer",
    "ff0004c2": "SEDP subscriptions secure writer",
    "ff0200c2": "WLP participant message secure writer",
    "ff0202c3": "participant volatile message secure writer",
    "ff0101c2": "SPDP reliable participant secure writer",
}

LINKTYPE_ETHERNET, LINKTYPE_LINUX_SLL, LINKTYPE_LINUX_SLL2 = 1, 113, 276
ETHERTYPE_IPV4, ETHERTYPE_VLAN, ETHERTYPE_QINQ = 0x0800, 0x8100, 0x88A8
IPPROTO_UDP = 17


class BadCapture(Exception):
    """The file cannot be read as a classic pcap capture."""


def writer_name(writer_id):
    kind = writer_id[-2:]
    if writer_id in PLAINTEXT_BY_DESIGN:
        return PLAINTEXT_BY_DESIGN[writer_id]
    if writer_id in BUILTIN_WRITERS:
        return BUILTIN_WRITERS[writer_id]
    # Entity kind octet (DDSI-RTPS 9.3.1.2): 0x02/0x03 user writer, 0xc2/0xc3 builtin writer.
    return {"02": "user writer (with key)", "03": "user writer (no key)"}.get(kind, "writer")


def read_pcap(path):
    """Yields (link_type, frame bytes, captured_whole) for every record of a classic pcap file."""
    try:
        with open(path, "rb") as f:
            data = f.read()
    except OSError as e:
        raise BadCapture(f"{path}: cannot read: {e.strerror}") from None
    if len(data) < 24:
        raise BadCapture(f"{path}: not a pcap file ({len(data)} bytes, shorter than the 24-byte header)")
    magic = data[:4]
    endian = {b"\xd4\xc3\xb2\xa1": "<", b"\xa1\xb2\xc3\xd4": ">",   # microsecond timestamps
              b"\x4d\x3c\xb2\xa1": "<", b"\xa1\xb2\x3c\x4d": ">"}.get(magic)  # nanosecond
    if endian is None:
        if magic == b"\x0a\x0d\x0d\x0a":
            raise BadCapture(f"{path}: a pcapng file; only classic pcap is read (tcpdump -w writes it)")
        raise BadCapture(f"{path}: not a pcap file (magic {magic.hex()})")
    _, _, _, _, _, network = struct.unpack(endian + "HHiIII", data[4:24])
    link_type = network & 0x0FFFFFFF  # the upper bits may carry FCS information
    if link_type not in (LINKTYPE_ETHERNET, LINKTYPE_LINUX_SLL, LINKTYPE_LINUX_SLL2):
        raise BadCapture(f"{path}: link type {link_type} is not handled (Ethernet 1, Linux SLL 113, SLL2 276)")
    offset, index = 24, 0
    while offset < len(data):
        if offset + 16 > len(data):
            raise BadCapture(f"{path}: truncated: record {index} header at byte {offset} is cut short")
        _, _, incl_len, orig_len = struct.unpack(endian + "IIII", data[offset:offset + 16])
        offset += 16
        if offset + incl_len > len(data):
            raise BadCapture(f"{path}: truncated: record {index} at byte {offset - 16} claims {incl_len} bytes, "
                             f"{len(data) - offset} remain")
        yield link_type, data[offset:offset + incl_len], incl_len >= orig_len
        offset += incl_len
        index += 1


def ipv4_of_frame(link_type, frame):
    """The IPv4 packet a frame carries, or None."""
    if link_type == LINKTYPE_ETHERNET:
        if len(frame) < 14:
            return None
        ethertype, pos = struct.unpack(">H", frame[12:14])[0], 14
        while ethertype in (ETHERTYPE_VLAN, ETHERTYPE_QINQ) and len(frame) >= pos + 4:
            ethertype, pos = struct.unpack(">H", frame[pos + 2:pos + 4])[0], pos + 4
    elif link_type == LINKTYPE_LINUX_SLL:  # 16 bytes, the protocol last
        if len(frame) < 16:
            return None
        ethertype, pos = struct.unpack(">H", frame[14:16])[0], 16
    else:  # SLL2: 20 bytes, the protocol first
        if len(frame) < 20:
            return None
        ethertype, pos = struct.unpack(">H", frame[0:2])[0], 20
    return frame[pos:] if ethertype == ETHERTYPE_IPV4 else None


class Analysis:
    def __init__(self, forbidden, allowed_in_handshake=()):
        self.forbidden = [(s, s.encode("utf-8")) for s in forbidden]
        self.allowed_in_handshake = sorted(allowed_in_handshake)
        self.frames = 0
        self.frames_cut_short = 0
        self.ipv4_udp_datagrams = 0
        self.other_frames = 0
        self.ip_fragments = 0
        self.reassembled_datagrams = 0
        self.fragments = {}  # (src, dst, id, proto) -> {offset: bytes}, and "last" -> total length
        self.rtps_messages = 0
        self.non_rtps_udp = 0
        self.malformed_rtps = 0
        self.submessages = {}
        self.plaintext_data = {}  # writer id -> count
        self.forbidden_hits = {s: {"datagrams": 0, "in": {}} for s, _ in self.forbidden}

    def frame(self, link_type, frame, whole):
        self.frames += 1
        if not whole:
            self.frames_cut_short += 1
        ip = ipv4_of_frame(link_type, frame)
        if ip is None or len(ip) < 20 or ip[0] >> 4 != 4:
            self.other_frames += 1
            return
        header_len = (ip[0] & 0x0F) * 4
        total_len = struct.unpack(">H", ip[2:4])[0]
        ip = ip[:total_len]  # drop the Ethernet padding
        if ip[9] != IPPROTO_UDP or len(ip) < header_len:
            self.other_frames += 1
            return
        flags_offset = struct.unpack(">H", ip[6:8])[0]
        more_fragments, fragment_offset = flags_offset & 0x2000, (flags_offset & 0x1FFF) * 8
        body = ip[header_len:]
        if more_fragments or fragment_offset:
            self.ip_fragments += 1
            body = self.reassemble((ip[12:16], ip[16:20], ip[4:6]), fragment_offset, more_fragments, body)
            if body is None:
                return
            self.reassembled_datagrams += 1
        if len(body) < 8:
            self.other_frames += 1
            return
        udp_len = struct.unpack(">H", body[4:6])[0]
        self.udp_payload(body[8:max(8, udp_len)])

    def reassemble(self, key, offset, more, piece):
        entry = self.fragments.setdefault(key, {"pieces": {}, "total": None})
        entry["pieces"][offset] = piece
        if not more:
            entry["total"] = offset + len(piece)
        if entry["total"] is None:
            return None
        whole, pos = bytearray(), 0
        for start in sorted(entry["pieces"]):
            if start > pos:
                return None  # a hole: not every fragment is here yet
            whole += entry["pieces"][start][pos - start:]
            pos = max(pos, start + len(entry["pieces"][start]))
        if pos < entry["total"]:
            return None
        del self.fragments[key]
        return bytes(whole[:entry["total"]])

    def udp_payload(self, payload):
        self.ipv4_udp_datagrams += 1
        spans = []  # (start, end, where) of each top-level submessage, for the forbidden strings
        is_rtps = payload[:4] == b"RTPS" and len(payload) >= RTPS_HEADER_SIZE
        if is_rtps:
            self.rtps_messages += 1
            spans = self.rtps_message(payload)
        else:
            self.non_rtps_udp += 1
        for text, needle in self.forbidden:
            found = payload.find(needle)
            if found < 0:
                continue
            hit = self.forbidden_hits[text]
            hit["datagrams"] += 1
            while found >= 0:
                where = next((w for start, end, w in spans if start <= found < end),
                             "RTPS header" if is_rtps else "a UDP payload that is not RTPS")
                hit["in"][where] = hit["in"].get(where, 0) + 1
                found = payload.find(needle, found + 1)

    def rtps_message(self, message):
        spans, pos = [], RTPS_HEADER_SIZE
        while pos < len(message):
            if pos + 4 > len(message):
                self.malformed_rtps += 1
                break
            kind, flags = message[pos], message[pos + 1]
            length = struct.unpack("<H" if flags & 0x01 else ">H", message[pos + 2:pos + 4])[0]
            body_start = pos + 4
            # 0 means "to the end of the message", except for PAD and INFO_TS, whose body can be
            # empty (DDSI-RTPS 2.3, 9.4.5.1.3).
            body_end = len(message) if length == 0 and kind not in (PAD, INFO_TS) else body_start + length
            if body_end > len(message):
                self.malformed_rtps += 1
                body_end = len(message)
            # 0x80-0xff are vendor-specific (Fast DDS appends one to every message it sends).
            name = SUBMESSAGE_KINDS.get(kind, f"vendor 0x{kind:02x}" if kind >= 0x80 else f"0x{kind:02x}")
            self.submessages[name] = self.submessages.get(name, 0) + 1
            where = name
            if kind in (DATA, DATA_FRAG) and body_end - body_start >= 12:
                # extraFlags (2), octetsToInlineQos (2), readerId (4), writerId (4): entity ids are
                # octet arrays, the same in either endianness.
                writer_id = message[body_start + 8:body_start + 12].hex()
                self.plaintext_data[writer_id] = self.plaintext_data.get(writer_id, 0) + 1
                where = f"{name} from writer {writer_id} ({writer_name(writer_id)})"
            spans.append((pos, body_end, where))
            pos = body_end
        return spans

    def summary(self):
        exposed = {w: n for w, n in self.plaintext_data.items() if w not in PLAINTEXT_BY_DESIGN}
        return {
            "frames": self.frames,
            "frames_cut_short": self.frames_cut_short,
            "ipv4_udp_datagrams": self.ipv4_udp_datagrams,
            "other_frames": self.other_frames,
            "ip_fragments": self.ip_fragments,
            "reassembled_datagrams": self.reassembled_datagrams,
            "incomplete_datagrams": len(self.fragments),
            "rtps_messages": self.rtps_messages,
            "non_rtps_udp": self.non_rtps_udp,
            "malformed_rtps": self.malformed_rtps,
            "submessages": dict(sorted(self.submessages.items())),
            "security_submessages": {k: self.submessages.get(k, 0) for k in SECURITY_KINDS},
            "plaintext_data": {
                "exposed": sum(exposed.values()),
                "exposed_by_writer": {w: {"count": n, "writer": writer_name(w)} for w, n in sorted(exposed.items())},
                "by_design": {w: self.plaintext_data.get(w, 0) for w in PLAINTEXT_BY_DESIGN},
            },
            "forbidden": self.forbidden_hits,
            "allowed_in_handshake": self.allowed_in_handshake,
            "visible_in_handshake": sorted(t for t, hit in self.forbidden_hits.items()
                                           if hit["datagrams"] and only_in_handshake(hit)),
        }


def only_in_handshake(hit):
    """Every occurrence inside the authentication handshake's messages (writer 000201c3)."""
    return all(where.split(" (")[0].endswith("from writer " + HANDSHAKE_WRITER) for where in hit["in"])


def findings(summary, expect, min_rtps):
    found = []
    if summary["rtps_messages"] < min_rtps:
        found.append(f"{summary['rtps_messages']} RTPS messages, fewer than --min-rtps {min_rtps}: "
                     "the capture did not see the run")
    exposed = summary["plaintext_data"]["exposed_by_writer"]
    if expect == "protected":
        for writer_id, entry in exposed.items():
            found.append(f"plaintext DATA from writer {writer_id} ({entry['writer']}): {entry['count']} submessages")
        for text, hit in summary["forbidden"].items():
            if hit["datagrams"] and not (text in summary["allowed_in_handshake"] and only_in_handshake(hit)):
                places = "; ".join(f"{w}: {n}" for w, n in sorted(hit["in"].items()))
                found.append(f"'{text}' seen in {hit['datagrams']} datagrams ({places})")
        if summary["frames_cut_short"]:
            found.append(f"{summary['frames_cut_short']} frames cut short by the snap length: not all was read")
        if summary["incomplete_datagrams"]:
            found.append(f"{summary['incomplete_datagrams']} fragmented datagrams never complete: not all was read")
    else:
        if not exposed:
            found.append("no plaintext DATA outside SPDP and the authentication handshake")
        for text, hit in summary["forbidden"].items():
            if not hit["datagrams"]:
                found.append(f"'{text}' not seen in any datagram")
    return found


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("pcap", nargs="+", help="capture files (tcpdump -w)")
    parser.add_argument("--expect", choices=("protected", "plaintext"), required=True)
    parser.add_argument("--forbid", action="append", default=[], metavar="STRING",
                        help="a string that must not (protected) / must (plaintext) be on the wire; repeatable")
    parser.add_argument("--allow-in-handshake", action="append", default=[], metavar="STRING",
                        help="a --forbid string that may appear in the authentication handshake only (writer "
                             "000201c3, whose permissions documents DDS Security sends signed, not encrypted); "
                             "anywhere else it still fails --expect protected; repeatable")
    parser.add_argument("--min-rtps", type=int, default=1, metavar="N",
                        help="at least N RTPS messages must have been captured (default 1)")
    args = parser.parse_args(argv)
    if any(not s for s in args.forbid):
        parser.error("--forbid: the empty string is in everything")

    if any(s not in args.forbid for s in args.allow_in_handshake):
        parser.error("--allow-in-handshake: give the string with --forbid too")
    analysis = Analysis(args.forbid, args.allow_in_handshake)
    try:
        for path in args.pcap:
            for link_type, frame, whole in read_pcap(path):
                analysis.frame(link_type, frame, whole)
    except BadCapture as e:
        print(f"rtps_capture: {e}", file=sys.stderr)
        return 2
    summary = analysis.summary()
    summary["files"] = args.pcap
    summary["expect"] = args.expect
    found = findings(summary, args.expect, args.min_rtps)
    summary["verdict"] = "fail" if found else "pass"
    summary["findings"] = found
    print(json.dumps(summary, indent=2))
    for line in found:
        print(f"rtps_capture: expected {args.expect}: {line}", file=sys.stderr)
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
