/* pl_proto.h - the patchline span-streaming protocol: ONE header shared by the
 * host streamer (src/stream/), the in-process virtual board, the link model
 * (rtl_model/link.c) and the RP2040 firmware (firmware/); it lives in the
 * top-level include/ because it belongs to none of them. Pure C99 (the
 * board's core is freestanding C99), fixed-width, little-endian on the wire,
 * with the one set of little-endian field helpers (plp_get16 ... plp_put32)
 * all of them use. See docs/protocol.md for the prose and the comparison
 * with Linux GUD.
 *
 * Transport: a vendor-class interface (bInterfaceClass 0xFF) with one bulk OUT
 * endpoint (the stream) and one bulk IN endpoint (reserved; status travels on
 * EP0). Default VID:PID 1209:0001 (pid.codes test ID).
 *
 * The bulk OUT stream is a sequence of messages. A message may be split
 * across USB packets and transfers at any byte. Each message:
 *   plp_hdr_t (8 bytes) then `length` payload bytes.
 * Order within a frame: FRAME_BEGIN, then LINE messages with strictly
 * increasing y, each followed by exactly span_count SPAN messages with
 * increasing, non-overlapping x, then FRAME_END. Pixels not covered by a span
 * show the frame's background colour.
 */
#ifndef PL_PROTO_H
#define PL_PROTO_H

#include <stdint.h>

#define PLP_VERSION 1
#define PLP_MAGIC 0x4C50u /* "PL" as bytes 'P' 'L' */
#define PLP_DEFAULT_VID 0x1209u
#define PLP_DEFAULT_PID 0x0001u

enum plp_type {
    PLP_FRAME_BEGIN = 1,
    PLP_LINE = 2,
    PLP_SPAN = 3,
    PLP_FRAME_END = 4,
};

enum plp_format {
    PLP_FMT_RGB565 = 0, /* 2 bytes a pixel, little-endian: r << 11 | g << 5 | b */
    PLP_FMT_RGB888 = 1, /* 3 bytes a pixel: r, g, b */
};

enum plp_compression {
    PLP_COMP_NONE = 0,
    PLP_COMP_RLD565 = 1, /* run-length + delta tokens for RGB565 (docs/protocol.md) */
};

/* Message header, 8 bytes on the wire (fields little-endian). */
typedef struct plp_hdr {
    uint16_t magic;  /* PLP_MAGIC */
    uint8_t type;    /* enum plp_type */
    uint8_t flags;   /* 0 (reserved) */
    uint32_t length; /* payload bytes that follow */
} plp_hdr_t;
#define PLP_HDR_BYTES 8

/* FRAME_BEGIN payload, 16 bytes. */
typedef struct plp_frame_begin {
    uint32_t frame;       /* frame number, host-chosen */
    uint16_t width, height;
    uint8_t format;       /* enum plp_format */
    uint8_t compression;  /* enum plp_compression */
    uint16_t reserved;    /* 0 */
    uint32_t background;  /* 0x00RRGGBB */
} plp_frame_begin_t;
#define PLP_FRAME_BEGIN_BYTES 16

/* LINE payload, 4 bytes. */
typedef struct plp_line {
    uint16_t y;
    uint16_t span_count;
} plp_line_t;
#define PLP_LINE_BYTES 4

/* SPAN payload: 4 bytes of x and length (pixels), then the pixels: raw
 * (length * bytes per pixel) or, with compression, the token stream. */
typedef struct plp_span {
    uint16_t x;
    uint16_t length;
} plp_span_t;
#define PLP_SPAN_BYTES 4

/* FRAME_END payload, 4 bytes: CRC-32 (IEEE 802.3, reflected, init and xorout
 * 0xFFFFFFFF, as zlib's crc32) of the whole frame as the board should show it:
 * width * height pixels, row-major, in the frame's format on the wire
 * (RGB565 little-endian, RGB888 r g b), background where no span. */
#define PLP_FRAME_END_BYTES 4

/* Largest payload the board accepts in one message (a span of 16384 RGB888
 * pixels plus its 4 bytes). Longer lengths are rejected as malformed. */
#define PLP_MAX_PAYLOAD (4u + 16384u * 3u)

/* ---- control requests on EP0 (vendor, recipient interface) ---- */
#define PLP_REQ_TYPE_IN 0xC1u  /* device-to-host | vendor | interface */
#define PLP_REQ_TYPE_OUT 0x41u /* host-to-device | vendor | interface */
enum plp_request {
    PLP_REQ_GET_INFO = 1,   /* IN, plp_info_t */
    PLP_REQ_GET_STATUS = 2, /* IN, plp_status_t */
    PLP_REQ_RESET = 3,      /* OUT, no data: drop any partial frame, clear counters */
    PLP_REQ_GET_COUNTERS = 4, /* IN, 16 bytes (below); older boards stall it */
};

/* GET_COUNTERS reply, 16 bytes: four u32 LE, in this order: bytes_received
 * (bulk OUT stream bytes), frames_begun, bus_resets, usb_errors. Cleared by
 * RESET, like the status. The struct names the fields (the RP2040 board
 * keeps its counters in one). */
typedef struct plp_counters {
    uint32_t bytes_received; /* bulk OUT stream bytes handed to the parser */
    uint32_t frames_begun;   /* FRAME_BEGIN messages accepted */
    uint32_t bus_resets;     /* USB bus resets seen (each restarts the parser) */
    uint32_t usb_errors;     /* refused (stalled) SETUPs and SIE receive errors */
} plp_counters_t;
#define PLP_COUNTERS_BYTES 16

#define PLP_INFO_MAGIC 0x31424C50u /* "PLB1" */
enum plp_feature {
    PLP_FEAT_RLD565 = 1u << 0, /* accepts PLP_COMP_RLD565 */
};

/* GET_INFO reply, 20 bytes. */
typedef struct plp_info {
    uint32_t magic;        /* PLP_INFO_MAGIC */
    uint16_t version;      /* PLP_VERSION */
    uint16_t width, height;/* the display */
    uint8_t formats;       /* bit per enum plp_format */
    uint8_t features;      /* enum plp_feature bits */
    uint32_t max_transfer; /* largest bulk OUT transfer the device takes, bytes */
    uint32_t reserved;
} plp_info_t;
#define PLP_INFO_BYTES 20

enum plp_error {
    PLP_OK = 0,
    PLP_E_MAGIC = 1,     /* a header without PLP_MAGIC */
    PLP_E_TYPE = 2,      /* unknown message type */
    PLP_E_LENGTH = 3,    /* a length that does not fit the message */
    PLP_E_SPAN = 4,      /* x + length beyond the width, overlap, or pixels not matching */
    PLP_E_LINE = 5,      /* y out of order or out of range, or spans missing */
    PLP_E_NO_BEGIN = 6,  /* LINE, SPAN or FRAME_END without FRAME_BEGIN */
    PLP_E_TRUNCATED = 7, /* FRAME_BEGIN while a frame is open (the previous stopped half-way) */
    PLP_E_FORMAT = 8,    /* unsupported format, compression or frame size */
    PLP_E_CRC = 9,       /* FRAME_END CRC differs from what the board computed */
    PLP_E_COUNT
};

/* GET_STATUS reply, 8 + 4 * PLP_E_COUNT bytes. */
typedef struct plp_status {
    uint32_t frames_shown; /* frames completed with a matching CRC */
    uint32_t last_crc;     /* CRC the board computed for the last completed frame */
    uint32_t errors[PLP_E_COUNT]; /* per enum plp_error (errors[0]: malformed bytes skipped) */
    uint16_t last_error;   /* enum plp_error */
    uint16_t reserved;
} plp_status_t;
#define PLP_STATUS_BYTES (8u + 4u * PLP_E_COUNT + 4u)

/* ---- little-endian fields: the only copy (host, board, link model, tests) ---- */
static inline uint16_t plp_get16(const uint8_t *p) { return (uint16_t)(p[0] | (unsigned)p[1] << 8); }
static inline uint32_t plp_get32(const uint8_t *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}
static inline void plp_put16(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)(v & 0xFFu);
    p[1] = (uint8_t)((v >> 8) & 0xFFu);
}
static inline void plp_put32(uint8_t *p, uint32_t v)
{
    plp_put16(p, v & 0xFFFFu);
    plp_put16(p + 2, v >> 16);
}

/* ---- compile-time size checks: each *_BYTES is the sum of its message's
 * fields (the wire has no padding; the structs name the fields in wire
 * order). _Static_assert from C11; the C99 build (the board's core) gets the
 * same check as an array whose size is negative when it fails. ---- */
#define PLP__FIELD(t, f) sizeof(((t *)0)->f)
#if defined(__STDC_VERSION__) && __STDC_VERSION__ >= 201112L
#define PLP__STATIC_ASSERT(c, what) _Static_assert(c, what)
#else
#define PLP__STATIC_ASSERT2(c, line) typedef char plp__static_assert_##line[(c) ? 1 : -1]
#define PLP__STATIC_ASSERT1(c, line) PLP__STATIC_ASSERT2(c, line)
#define PLP__STATIC_ASSERT(c, what) PLP__STATIC_ASSERT1(c, __LINE__)
#endif
PLP__STATIC_ASSERT(PLP_HDR_BYTES == PLP__FIELD(plp_hdr_t, magic) + PLP__FIELD(plp_hdr_t, type) +
                                        PLP__FIELD(plp_hdr_t, flags) + PLP__FIELD(plp_hdr_t, length),
                   "PLP_HDR_BYTES: magic, type, flags, length");
PLP__STATIC_ASSERT(PLP_FRAME_BEGIN_BYTES ==
                       PLP__FIELD(plp_frame_begin_t, frame) + PLP__FIELD(plp_frame_begin_t, width) +
                           PLP__FIELD(plp_frame_begin_t, height) + PLP__FIELD(plp_frame_begin_t, format) +
                           PLP__FIELD(plp_frame_begin_t, compression) + PLP__FIELD(plp_frame_begin_t, reserved) +
                           PLP__FIELD(plp_frame_begin_t, background),
                   "PLP_FRAME_BEGIN_BYTES: frame, width, height, format, compression, reserved, background");
PLP__STATIC_ASSERT(PLP_LINE_BYTES == PLP__FIELD(plp_line_t, y) + PLP__FIELD(plp_line_t, span_count),
                   "PLP_LINE_BYTES: y, span_count");
PLP__STATIC_ASSERT(PLP_SPAN_BYTES == PLP__FIELD(plp_span_t, x) + PLP__FIELD(plp_span_t, length),
                   "PLP_SPAN_BYTES: x, length");
PLP__STATIC_ASSERT(PLP_FRAME_END_BYTES == sizeof(uint32_t), "PLP_FRAME_END_BYTES: the CRC-32");
PLP__STATIC_ASSERT(PLP_COUNTERS_BYTES ==
                       PLP__FIELD(plp_counters_t, bytes_received) + PLP__FIELD(plp_counters_t, frames_begun) +
                           PLP__FIELD(plp_counters_t, bus_resets) + PLP__FIELD(plp_counters_t, usb_errors),
                   "PLP_COUNTERS_BYTES: bytes_received, frames_begun, bus_resets, usb_errors");
PLP__STATIC_ASSERT(PLP_INFO_BYTES == PLP__FIELD(plp_info_t, magic) + PLP__FIELD(plp_info_t, version) +
                                         PLP__FIELD(plp_info_t, width) + PLP__FIELD(plp_info_t, height) +
                                         PLP__FIELD(plp_info_t, formats) + PLP__FIELD(plp_info_t, features) +
                                         PLP__FIELD(plp_info_t, max_transfer) + PLP__FIELD(plp_info_t, reserved),
                   "PLP_INFO_BYTES: magic, version, width, height, formats, features, max_transfer, reserved");
PLP__STATIC_ASSERT(PLP_STATUS_BYTES ==
                       PLP__FIELD(plp_status_t, frames_shown) + PLP__FIELD(plp_status_t, last_crc) +
                           PLP__FIELD(plp_status_t, errors) + PLP__FIELD(plp_status_t, last_error) +
                           PLP__FIELD(plp_status_t, reserved),
                   "PLP_STATUS_BYTES: frames_shown, last_crc, errors[PLP_E_COUNT], last_error, reserved");


#endif
