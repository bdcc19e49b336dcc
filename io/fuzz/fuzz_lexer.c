/*
 * fuzz_lexer.c - libFuzzer harness for the frame lexer (io_frames.c).
 * The input is split into reads at lengths taken from its own first byte,
 * as a serial port would split it.  Invariants checked on every input:
 * each frame delivered re-encodes to bytes that decode to the same frame
 * (nothing half-decoded escapes), no more frames than the bytes allow,
 * and flushing leaves the lexer hunting.  Built and run by run.sh.
 */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "io_frames.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static unsigned long g_frames;

static void
check(void *ctx, const io_frame *f)
{
    uint8_t b[IO_FRAME_MAX];
    io_frame g;
    int len = io_frame_encode(f, b, sizeof b);
    (void)ctx;
    if (len < IO_FRAME_MIN || io_frame_decode(b, (size_t)len, &g) != IO_FR_OK ||
        memcmp(&g, f, sizeof g) != 0)
        abort();
    g_frames++;
}

int
LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    io_lexer lx;
    size_t pos = 1, chunk;
    if (size == 0)
        return 0;
    chunk = (size_t)(data[0] % 64) + 1;
    g_frames = 0;
    io_lexer_init(&lx, check, NULL);
    while (pos < size) {
        size_t n = size - pos < chunk ? size - pos : chunk;
        io_lexer_feed(&lx, data + pos, n);
        pos += n;
    }
    io_lexer_flush(&lx);
    if (g_frames != lx.st.frames || lx.st.frames * IO_FRAME_MIN > size || lx.st.bytes != size - 1 ||
        lx.have != 0)
        abort();
    return 0;
}
