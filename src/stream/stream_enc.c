/* stream_enc.c - finished lines -> protocol messages (contract in stream.h).
 * Every field is serialised byte by byte, little-endian, whatever the host. */
#include <stdlib.h>
#include <string.h>

#include "grow.h"
#include "rld565.h"
#include "stream.h"

void pls_buf_free(pls_buf_t *b)
{
    free(b->data);
    memset(b, 0, sizeof *b);
}

/* Room for n more bytes; 0 or PL_ERR_NOMEM. */
static int buf_reserve(pls_buf_t *b, size_t n)
{
    if (n <= b->cap - b->len)
        return PL_OK;
    size_t nc = b->cap ? b->cap : 4096;
    while (nc - b->len < n) {
        if (nc > SIZE_MAX / 2)
            return PL_ERR_NOMEM;
        nc *= 2;
    }
    uint8_t *nd = realloc(b->data, nc);
    if (!nd)
        return PL_ERR_NOMEM;
    b->data = nd;
    b->cap = nc;
    return PL_OK;
}

/* Appends a header; the caller has reserved PLP_HDR_BYTES + length. */
static uint8_t *put_hdr(pls_buf_t *b, uint8_t type, uint32_t length)
{
    uint8_t *p = b->data + b->len;
    plp_put16(p, PLP_MAGIC);
    p[2] = type;
    p[3] = 0;
    plp_put32(p + 4, length);
    b->len += PLP_HDR_BYTES + length;
    return p + PLP_HDR_BYTES;
}

static uint32_t crc_table[256];
static int crc_ready;

static void crc_init(void)
{
    for (uint32_t i = 0; i < 256; i++) {
        uint32_t c = i;
        for (int k = 0; k < 8; k++)
            c = c & 1 ? (c >> 1) ^ 0xEDB88320u : c >> 1;
        crc_table[i] = c;
    }
    crc_ready = 1;
}

uint32_t pls_crc32(uint32_t crc, const uint8_t *p, size_t n)
{
    if (!crc_ready)
        crc_init();
    crc = ~crc;
    while (n--)
        crc = crc_table[(crc ^ *p++) & 0xFFu] ^ (crc >> 8);
    return ~crc;
}

int pls_bpp(uint8_t format) { return format == PLP_FMT_RGB565 ? 2 : 3; }

int pls_find_spans(const uint8_t *cov, int width, pls_span_t *out, int cap)
{
    int n = 0;
    for (int x = 0; x < width;) {
        if (!cov[x]) {
            x++;
            continue;
        }
        int x0 = x;
        while (x < width && cov[x])
            x++;
        if (n < cap) {
            out[n].x = (uint16_t)x0;
            out[n].length = (uint16_t)(x - x0);
        }
        n++;
    }
    return n;
}

/* One pixel in the wire format at p; returns its 565 value (for rld565). */
static uint16_t wire_px(uint8_t format, uint8_t r, uint8_t g, uint8_t b, uint8_t *p)
{
    uint16_t v = pls_rgb565(r, g, b);
    if (format == PLP_FMT_RGB565) {
        plp_put16(p, v);
    } else {
        p[0] = r;
        p[1] = g;
        p[2] = b;
    }
    return v;
}

/* Row -> the wire format in e->row (and 565 values in e->row565), the
 * background where cov is 0 (or cov NULL). */
static void row_to_wire(pls_enc_t *e, const uint8_t *rgb, const uint8_t *cov)
{
    const pls_frame_t *f = &e->f;
    int bpp = pls_bpp(f->format);
    uint8_t br = (uint8_t)(f->background >> 16), bg = (uint8_t)(f->background >> 8), bb = (uint8_t)f->background;
    for (int x = 0; x < f->width; x++) {
        uint8_t *p = e->row + (size_t)x * (size_t)bpp;
        if (cov && cov[x])
            e->row565[x] = wire_px(f->format, rgb[3 * x], rgb[3 * x + 1], rgb[3 * x + 2], p);
        else
            e->row565[x] = wire_px(f->format, br, bg, bb, p);
    }
}

/* Background rows up to (not including) row y into the CRC. */
static void crc_rows_to(pls_enc_t *e, int32_t y)
{
    if (e->next_y >= y)
        return;
    row_to_wire(e, NULL, NULL);
    size_t n = (size_t)e->f.width * (size_t)pls_bpp(e->f.format);
    for (; e->next_y < y; e->next_y++)
        e->crc = pls_crc32(e->crc, e->row, n);
}

int pls_enc_begin(pls_enc_t *e, const pls_frame_t *f, pls_buf_t *out)
{
    if (f->width < 1 || f->width > 16384 || f->height < 1 || f->height > 16384 ||
        (f->format != PLP_FMT_RGB565 && f->format != PLP_FMT_RGB888) ||
        (f->compression != PLP_COMP_NONE && f->compression != PLP_COMP_RLD565) ||
        (f->compression == PLP_COMP_RLD565 && f->format != PLP_FMT_RGB565) || f->background > 0xFFFFFFu)
        return PL_ERR_RANGE;
    if (!e->row || e->f.width < f->width) {
        free(e->row);
        free(e->row565);
        free(e->tok);
        /* rld565 needs at most 3 bytes a pixel here (a token per pixel
         * and the literal); more than that and the span is split. */
        e->tok_cap = PLP_MAX_PAYLOAD - PLP_SPAN_BYTES;
        e->row = malloc((size_t)f->width * 3);
        e->row565 = malloc((size_t)f->width * sizeof *e->row565);
        e->tok = malloc(e->tok_cap);
        if (!e->row || !e->row565 || !e->tok) {
            pls_enc_free(e);
            return PL_ERR_NOMEM;
        }
    }
    e->f = *f;
    e->open = 1;
    e->next_y = 0;
    e->crc = 0;
    e->spans = 0;
    if (buf_reserve(out, PLP_HDR_BYTES + PLP_FRAME_BEGIN_BYTES))
        return PL_ERR_NOMEM;
    uint8_t *p = put_hdr(out, PLP_FRAME_BEGIN, PLP_FRAME_BEGIN_BYTES);
    plp_put32(p, f->frame);
    plp_put16(p + 4, f->width);
    plp_put16(p + 6, f->height);
    p[8] = f->format;
    p[9] = f->compression;
    plp_put16(p + 10, 0);
    plp_put32(p + 12, f->background);
    return PL_OK;
}

/* Appends the SPAN messages for pixels [x, x + len) of the current row;
 * *count grows by the spans written. */
static int put_span(pls_enc_t *e, int x, int len, pls_buf_t *out, uint16_t *count)
{
    int bpp = pls_bpp(e->f.format);
    const uint8_t *payload;
    size_t plen;
    if (e->f.compression == PLP_COMP_RLD565) {
        plen = rld565_encode(e->row565 + x, (uint16_t)len, e->tok, e->tok_cap);
        if (plen == 0 || plen > e->tok_cap) {
            /* Does not fit one message: halve (a one-pixel span always fits). */
            if (len < 2)
                return PL_ERR_RANGE;
            int h = len / 2, rc = put_span(e, x, h, out, count);
            return rc ? rc : put_span(e, x + h, len - h, out, count);
        }
        payload = e->tok;
    } else {
        plen = (size_t)len * (size_t)bpp; /* <= 16384 * 3: fits PLP_MAX_PAYLOAD */
        payload = e->row + (size_t)x * (size_t)bpp;
    }
    if (buf_reserve(out, PLP_HDR_BYTES + PLP_SPAN_BYTES + plen))
        return PL_ERR_NOMEM;
    uint8_t *p = put_hdr(out, PLP_SPAN, (uint32_t)(PLP_SPAN_BYTES + plen));
    plp_put16(p, (uint32_t)x);
    plp_put16(p + 2, (uint32_t)len);
    memcpy(p + PLP_SPAN_BYTES, payload, plen);
    (*count)++;
    e->spans++;
    return PL_OK;
}

int pls_enc_line(pls_enc_t *e, int y, const uint8_t *rgb, const uint8_t *cov, pls_buf_t *out)
{
    if (!e->open || y < e->next_y || y >= e->f.height)
        return PL_ERR_RANGE;
    crc_rows_to(e, y);
    row_to_wire(e, rgb, cov);
    e->crc = pls_crc32(e->crc, e->row, (size_t)e->f.width * (size_t)pls_bpp(e->f.format));
    e->next_y = y + 1;

    if (buf_reserve(out, PLP_HDR_BYTES + PLP_LINE_BYTES))
        return PL_ERR_NOMEM;
    size_t line_at = out->len;
    put_hdr(out, PLP_LINE, PLP_LINE_BYTES);
    uint16_t count = 0;
    for (int x = 0; x < e->f.width;) {
        if (!cov[x]) {
            x++;
            continue;
        }
        int x0 = x;
        while (x < e->f.width && cov[x])
            x++;
        int rc = put_span(e, x0, x - x0, out, &count);
        if (rc)
            return rc;
    }
    /* The count is known once the spans are out (a split adds spans); at
     * most width / 2 + 1 maximal runs, each split at most a few times. */
    uint8_t *lp = out->data + line_at + PLP_HDR_BYTES;
    plp_put16(lp, (uint32_t)y);
    plp_put16(lp + 2, count);
    return PL_OK;
}

int pls_enc_end(pls_enc_t *e, pls_buf_t *out, uint32_t *crc)
{
    if (!e->open)
        return PL_ERR_RANGE;
    crc_rows_to(e, e->f.height);
    if (buf_reserve(out, PLP_HDR_BYTES + PLP_FRAME_END_BYTES))
        return PL_ERR_NOMEM;
    plp_put32(put_hdr(out, PLP_FRAME_END, PLP_FRAME_END_BYTES), e->crc);
    e->open = 0;
    if (crc)
        *crc = e->crc;
    return PL_OK;
}

void pls_enc_free(pls_enc_t *e)
{
    PL_FREE_ZERO(e, e->row, e->row565, e->tok);
}

uint32_t pls_frame_crc(const pls_frame_t *f, const uint8_t *rgb, const uint8_t *cov)
{
    uint32_t crc = 0;
    uint8_t bg[3], px[3];
    int bpp = pls_bpp(f->format);
    wire_px(f->format, (uint8_t)(f->background >> 16), (uint8_t)(f->background >> 8), (uint8_t)f->background, bg);
    for (size_t i = 0; i < (size_t)f->width * f->height; i++) {
        if (cov[i]) {
            wire_px(f->format, rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2], px);
            crc = pls_crc32(crc, px, (size_t)bpp);
        } else {
            crc = pls_crc32(crc, bg, (size_t)bpp);
        }
    }
    return crc;
}

int pls_info_decode(const uint8_t *p, int n, plp_info_t *info)
{
    if (n < (int)PLP_INFO_BYTES)
        return PLT_E_PROTOCOL;
    info->magic = plp_get32(p);
    info->version = plp_get16(p + 4);
    info->width = plp_get16(p + 6);
    info->height = plp_get16(p + 8);
    info->formats = p[10];
    info->features = p[11];
    info->max_transfer = plp_get32(p + 12);
    info->reserved = plp_get32(p + 16);
    if (info->magic != PLP_INFO_MAGIC || info->version != PLP_VERSION || !info->width || !info->height ||
        !info->max_transfer || !info->formats)
        return PLT_E_PROTOCOL;
    return PLT_OK;
}

int pls_status_decode(const uint8_t *p, int n, plp_status_t *st)
{
    if (n < (int)PLP_STATUS_BYTES)
        return PLT_E_PROTOCOL;
    st->frames_shown = plp_get32(p);
    st->last_crc = plp_get32(p + 4);
    for (int k = 0; k < PLP_E_COUNT; k++)
        st->errors[k] = plp_get32(p + 8 + 4 * k);
    st->last_error = plp_get16(p + 8 + 4 * PLP_E_COUNT);
    st->reserved = plp_get16(p + 10 + 4 * PLP_E_COUNT);
    return PLT_OK;
}

const char *pls_board_error_name(unsigned e)
{
    static const char *const names[PLP_E_COUNT] = {
        "none (malformed bytes skipped)", "bad magic", "unknown message type", "bad length",
        "bad span",  "bad line",          "no FRAME_BEGIN",      "truncated frame",
        "unsupported format", "CRC mismatch",
    };
    return e < PLP_E_COUNT ? names[e] : "unknown";
}
