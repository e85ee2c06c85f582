#!/usr/bin/env python3
"""rtps_capture.py on captures built here, no network: a plaintext DATA from a user writer with a
forbidden string in it fails --expect protected and passes --expect plaintext; a message of only
SRTPS_PREFIX / SEC_BODY / SRTPS_POSTFIX the reverse; SPDP and the handshake writer stay allowed;
each link type, either byte order, a submessage "to the end", IP fragments, a string outside RTPS
and --min-rtps are read as they should; bad files exit 2 naming the file.

Usage: rtps_capture_selftest.py <path of rtps_capture.py>
"""
import json
import os
import struct
import subprocess
import sys
import tempfile
import unittest

ANALYZER = None
FORBIDDEN = "exo/torque_command"
USER_WRITER = bytes.fromhex("00000103")
SPDP_WRITER = bytes.fromhex("000100c2")
STATELESS_WRITER = bytes.fromhex("000201c3")
GUID_PREFIX = bytes(range(1, 13))


def rtps(*submessages):
    return b"RTPS" + bytes([2, 3, 1, 15]) + GUID_PREFIX + b"".join(submessages)


def submessage(kind, body, little_endian=True, length=None):
    flags = 0x01 if little_endian else 0x00
    size = len(body) if length is None else length
    return bytes([kind, flags]) + struct.pack("<H" if little_endian else ">H", size) + body


def data(writer_id, payload, little_endian=True, length=None):
    # extraFlags, octetsToInlineQos (16), readerId, writerId, writerSN (8), then the payload.
    body = b"\x00\x00" + struct.pack("<H" if little_endian else ">H", 16) + bytes(4) + writer_id + bytes(8) + payload
    return submessage(0x15, body, little_endian, length)


def cdr_string(text):
    raw = text.encode() + b"\x00"
    return struct.pack("<I", len(raw)) + raw


PLAINTEXT_MESSAGE = rtps(submessage(0x09, bytes(8)),
                         data(USER_WRITER, b"\x00\x01\x00\x00" + cdr_string(FORBIDDEN)))
PROTECTED_MESSAGE = rtps(submessage(0x33, bytes(range(20))), submessage(0x30, bytes(range(64, 128))),
                         submessage(0x34, bytes(range(16))))
SPDP_MESSAGE = rtps(data(SPDP_WRITER, b"\x00\x03\x00\x00" + bytes(32)),
                    data(STATELESS_WRITER, b"\x00\x01\x00\x00" + bytes(32)))


def ipv4_packets(payload, fragment_at=None, ident=7):
    """The IPv4 packets of one UDP datagram, split into two fragments at byte fragment_at of the
    UDP datagram (a multiple of 8) if given."""
    udp = struct.pack(">HHHH", 7411, 7413, 8 + len(payload), 0) + payload
    pieces = [(0, udp, False)] if fragment_at is None else [(0, udp[:fragment_at], True),
                                                            (fragment_at, udp[fragment_at:], False)]
    packets = []
    for offset, piece, more in pieces:
        flags_offset = (0x2000 if more else 0) | (offset // 8)
        header = struct.pack(">BBHHHBBH4s4s", 0x45, 0, 20 + len(piece), ident, flags_offset, 64, 17, 0,
                             bytes([10, 0, 0, 1]), bytes([10, 0, 0, 2]))
        packets.append(header + piece)
    return packets


def frame(link_type, ip_packet):
    if link_type == 1:
        return bytes(6) + bytes(6) + b"\x08\x00" + ip_packet
    if link_type == 113:
        return struct.pack(">HHH8sH", 0, 772, 6, bytes(8), 0x0800) + ip_packet
    return struct.pack(">HHIHBB8s", 0x0800, 0, 1, 772, 0, 6, bytes(8)) + ip_packet  # 276, SLL2


def pcap(payloads, link_type=1, byte_order="<", fragment_at=None, snap=None):
    out = struct.pack(byte_order + "IHHiIII", 0xA1B2C3D4, 2, 4, 0, 0, 262144, link_type)
    for i, payload in enumerate(payloads):
        for packet in ipv4_packets(payload, fragment_at, ident=i + 1):
            f = frame(link_type, packet)
            kept = f if snap is None else f[:snap]
            out += struct.pack(byte_order + "IIII", 1000 + i, 0, len(kept), len(f)) + kept
    return out


class RtpsCaptureTest(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()

    def tearDown(self):
        self.dir.cleanup()

    def write(self, content, name="capture.pcap"):
        path = os.path.join(self.dir.name, name)
        with open(path, "wb") as f:
            f.write(content)
        return path

    def run_analyzer(self, paths, expect, *extra):
        result = subprocess.run([sys.executable, ANALYZER, *paths, "--expect", expect, "--forbid", FORBIDDEN, *extra],
                                capture_output=True, text=True, check=False)
        summary = json.loads(result.stdout) if result.returncode in (0, 1) else None
        return result.returncode, summary, result.stderr

    def test_plaintext_user_data_and_its_string_fail_protected_and_pass_plaintext(self):
        path = self.write(pcap([PLAINTEXT_MESSAGE, PROTECTED_MESSAGE]))
        rc, summary, err = self.run_analyzer([path], "protected")
        self.assertEqual(rc, 1, err)
        self.assertEqual(summary["plaintext_data"]["exposed_by_writer"]["00000103"]["count"], 1)
        self.assertEqual(summary["forbidden"][FORBIDDEN]["datagrams"], 1)
        self.assertIn("plaintext DATA from writer 00000103", err)
        self.assertIn(f"'{FORBIDDEN}' seen in 1 datagrams (DATA from writer 00000103", err)
        rc, summary, err = self.run_analyzer([path], "plaintext")
        self.assertEqual(rc, 0, err)
        self.assertEqual(summary["rtps_messages"], 2)
        self.assertEqual(summary["submessages"], {"DATA": 1, "INFO_TS": 1, "SEC_BODY": 1, "SRTPS_POSTFIX": 1,
                                                  "SRTPS_PREFIX": 1})

    def test_a_protected_message_passes_protected_and_fails_plaintext(self):
        path = self.write(pcap([PROTECTED_MESSAGE, PROTECTED_MESSAGE]))
        rc, summary, err = self.run_analyzer([path], "protected", "--min-rtps", "2")
        self.assertEqual(rc, 0, err)
        self.assertEqual(summary["security_submessages"],
                         {"SEC_BODY": 2, "SEC_PREFIX": 0, "SEC_POSTFIX": 0, "SRTPS_PREFIX": 2, "SRTPS_POSTFIX": 2})
        self.assertEqual(summary["plaintext_data"]["exposed"], 0)
        rc, _, err = self.run_analyzer([path], "plaintext")
        self.assertEqual(rc, 1)
        self.assertIn("no plaintext DATA outside SPDP", err)
        self.assertIn(f"'{FORBIDDEN}' not seen", err)

    def test_spdp_and_the_handshake_writer_are_plaintext_by_design(self):
        path = self.write(pcap([SPDP_MESSAGE, PROTECTED_MESSAGE]))
        rc, summary, err = self.run_analyzer([path], "protected")
        self.assertEqual(rc, 0, err)
        self.assertEqual(summary["plaintext_data"]["by_design"], {"000100c2": 1, "000201c3": 1})

    def test_a_string_allowed_in_the_handshake_passes_there_only(self):
        handshake = rtps(data(bytes.fromhex("000201c3"), cdr_string(FORBIDDEN)))
        path = self.write(pcap([handshake, PROTECTED_MESSAGE]))
        rc, summary, err = self.run_analyzer([path], "protected", "--allow-in-handshake", FORBIDDEN)
        self.assertEqual(rc, 0, err)
        self.assertEqual(summary["visible_in_handshake"], [FORBIDDEN])
        rc, _, err = self.run_analyzer([path], "protected")  # not allowed: a finding
        self.assertEqual(rc, 1)
        self.assertIn("writer 000201c3", err)
        path = self.write(pcap([handshake, PLAINTEXT_MESSAGE]), "elsewhere.pcap")
        rc, summary, err = self.run_analyzer([path], "protected", "--allow-in-handshake", FORBIDDEN)
        self.assertEqual(rc, 1)
        self.assertEqual(summary["visible_in_handshake"], [])
        self.assertIn(f"'{FORBIDDEN}' seen in 2 datagrams", err)

    def test_min_rtps_is_enforced(self):
        path = self.write(pcap([PROTECTED_MESSAGE]))
        rc, _, err = self.run_analyzer([path], "protected", "--min-rtps", "2")
        self.assertEqual(rc, 1)
        self.assertIn("fewer than --min-rtps 2", err)

    def test_every_link_type_and_byte_order_reads_the_same(self):
        for link_type in (1, 113, 276):
            for byte_order in ("<", ">"):
                with self.subTest(link_type=link_type, byte_order=byte_order):
                    path = self.write(pcap([PLAINTEXT_MESSAGE], link_type, byte_order))
                    rc, summary, err = self.run_analyzer([path], "plaintext")
                    self.assertEqual(rc, 0, err)
                    self.assertEqual(summary["ipv4_udp_datagrams"], 1)

    def test_big_endian_submessages_and_length_zero_to_the_end(self):
        message = rtps(submessage(0x09, bytes(8), little_endian=False),
                       data(USER_WRITER, cdr_string(FORBIDDEN), little_endian=False, length=0))
        rc, summary, err = self.run_analyzer([self.write(pcap([message]))], "plaintext")
        self.assertEqual(rc, 0, err)
        self.assertEqual(summary["submessages"], {"DATA": 1, "INFO_TS": 1})
        self.assertEqual(summary["malformed_rtps"], 0)
        self.assertEqual(summary["forbidden"][FORBIDDEN]["in"],
                         {"DATA from writer 00000103 (user writer (no key))": 1})

    def test_a_string_across_two_ip_fragments_is_found(self):
        message = rtps(submessage(0x33, bytes(20)), submessage(0x30, bytes(3) + cdr_string(FORBIDDEN) + bytes(40)))
        at = message.index(FORBIDDEN.encode()) + 8 + 4  # UDP header, then inside the string
        at -= at % 8
        self.assertTrue(message.index(FORBIDDEN.encode()) + 8 < at < message.index(FORBIDDEN.encode()) + 8 + len(FORBIDDEN))
        rc, summary, err = self.run_analyzer([self.write(pcap([message], fragment_at=at))], "protected")
        self.assertEqual(rc, 1)
        self.assertEqual(summary["ip_fragments"], 2)
        self.assertEqual(summary["reassembled_datagrams"], 1)
        self.assertIn(f"'{FORBIDDEN}' seen in 1 datagrams (SEC_BODY: 1)", err)

    def test_a_string_outside_rtps_is_found(self):
        rc, _, err = self.run_analyzer([self.write(pcap([b"hello " + FORBIDDEN.encode()]))], "protected",
                                       "--min-rtps", "0")
        self.assertEqual(rc, 1)
        self.assertIn("a UDP payload that is not RTPS: 1", err)

    def test_what_was_not_read_is_not_protected(self):
        rc, _, err = self.run_analyzer([self.write(pcap([PROTECTED_MESSAGE], snap=60))], "protected")
        self.assertEqual(rc, 1)
        self.assertIn("cut short by the snap length", err)
        one_fragment = pcap([PROTECTED_MESSAGE], fragment_at=48)
        header_len = 24 + 16 + 14 + 20 + 48  # keep the global header and the first fragment only
        rc, _, err = self.run_analyzer([self.write(one_fragment[:header_len])], "protected", "--min-rtps", "0")
        self.assertEqual(rc, 1)
        self.assertIn("never complete", err)

    def test_bad_input_exits_2_naming_the_file(self):
        valid = pcap([PROTECTED_MESSAGE])
        cases = {
            "empty.pcap": (b"", "shorter than the 24-byte header"),
            "text.pcap": (b"this is not a capture at all, just text", "not a pcap file"),
            "ng.pcap": (b"\x0a\x0d\x0d\x0a" + bytes(40), "pcapng"),
            "cut.pcap": (valid[:-5], "truncated"),
            "raw.pcap": (valid[:20] + struct.pack("<I", 101) + valid[24:], "link type 101"),
        }
        for name, (content, message) in cases.items():
            with self.subTest(name=name):
                path = self.write(content, name)
                rc, _, err = self.run_analyzer([path], "protected")
                self.assertEqual(rc, 2, err)
                self.assertIn(path, err)
                self.assertIn(message, err)
        missing = os.path.join(self.dir.name, "missing.pcap")
        rc, _, err = self.run_analyzer([missing], "protected")
        self.assertEqual(rc, 2)
        self.assertIn(missing, err)


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    ANALYZER = sys.argv.pop(1)
    unittest.main()
