/*
 * Native kernels for the AVA v1 texture codec (spec section 1.2, R10-R12, R14).
 *
 * avalint.format.codec.rle is the public interface and holds the reference (pure
 * Python) implementation of every kernel here; the two must agree byte for
 * byte.  This module only does the loops: argument meaning, dimension checks
 * and array shapes are rle.py's business, but every function still validates
 * what it is given so that no input can crash the interpreter.
 *
 * Buffers come in through the buffer protocol ("y*" / "w*"), so the module
 * builds without numpy headers.  The hot loops run with the GIL released: the
 * exported buffers stay pinned until PyBuffer_Release.
 */

#define PY_SSIZE_T_CLEAN
#include <Python.h>

#include <stdint.h>
#include <string.h>

#define MAX_PACKET 128 /* R11: a literal or a run yields at most 128 bytes */

/* ------------------------------------------------------------------ */
/* A growable int64 array for the scan's event lists.                  */
/* Uses the raw allocator so that it can grow with the GIL released.   */

typedef struct {
    int64_t *items;
    Py_ssize_t len;
    Py_ssize_t cap;
} i64vec;

static int
i64vec_push(i64vec *vec, int64_t value)
{
    if (vec->len == vec->cap) {
        if (vec->cap > PY_SSIZE_T_MAX / 2 / (Py_ssize_t)sizeof(int64_t)) {
            return -1;
        }
        Py_ssize_t cap = vec->cap ? 2 * vec->cap : 16;
        int64_t *items = PyMem_RawRealloc(vec->items, (size_t)cap * sizeof(int64_t));
        if (items == NULL) {
            return -1;
        }
        vec->items = items;
        vec->cap = cap;
    }
    vec->items[vec->len++] = value;
    return 0;
}

static PyObject *
i64vec_to_bytes(const i64vec *vec)
{
    return PyBytes_FromStringAndSize((const char *)vec->items,
                                     vec->len * (Py_ssize_t)sizeof(int64_t));
}

/* ------------------------------------------------------------------ */
/* Dimension checks.  rle.py checks the same bounds first, so these    */
/* only fire when the module is called directly.                       */

static int
check_dims(Py_ssize_t width, Py_ssize_t height)
{
    if (width < 1 || height < 1) {
        PyErr_Format(PyExc_ValueError,
                     "texture dimensions must be at least 1, got %zd x %zd",
                     width, height);
        return -1;
    }
    if (height > PY_SSIZE_T_MAX / 4) {
        PyErr_Format(PyExc_ValueError,
                     "texture height %zd is too large", height);
        return -1;
    }
    return 0;
}

/* 4 * width * height, or -1 when it does not fit in Py_ssize_t. */
static Py_ssize_t
pixel_bytes(Py_ssize_t width, Py_ssize_t height)
{
    Py_ssize_t nrows = 4 * height; /* check_dims bounded height */
    if (width > PY_SSIZE_T_MAX / nrows) {
        return -1;
    }
    return width * nrows;
}

static int
check_out(const Py_buffer *out, Py_ssize_t width, Py_ssize_t height)
{
    Py_ssize_t total = pixel_bytes(width, height);
    if (total < 0) {
        PyErr_Format(PyExc_ValueError,
                     "a %zd x %zd texture does not fit in memory", width, height);
        return -1;
    }
    if (out->len != total) {
        PyErr_Format(PyExc_ValueError,
                     "output buffer holds %zd bytes, a %zd x %zd texture needs %zd",
                     out->len, width, height, total);
        return -1;
    }
    return 0;
}

/* ------------------------------------------------------------------ */
/* The per-row reading (R10, R11).                                     */
/*                                                                     */
/* Each of the 4 * height channel rows is read packet by packet until  */
/* it holds width bytes.  A packet that would go past the row end is   */
/* an overrun: it is clipped and the next row starts at the next       */
/* packet.  -128 is skipped.  When the data ends inside a row (between */
/* packets, or inside a packet) the reading stops: truncation.         */

typedef struct {
    /* event lists; the scan fills them, decoding leaves them NULL */
    i64vec *row_offsets;
    i64vec *overruns; /* flat (channel_row, packet_offset, excess) triples */
    i64vec *noops;
    /* results */
    Py_ssize_t consumed;
    Py_ssize_t rows_complete;
    Py_ssize_t truncated_offset; /* -1 when not truncated */
    Py_ssize_t produced;         /* pixel bytes produced, <= 64 * size (R12) */
    int nomem;
} row_reading;

static void
read_rows(const uint8_t *data, Py_ssize_t size, Py_ssize_t width,
          Py_ssize_t nrows, uint8_t *out, row_reading *rr)
{
    Py_ssize_t pos = 0;
    Py_ssize_t row;

    rr->truncated_offset = -1;
    rr->produced = 0;
    rr->nomem = 0;
    for (row = 0; row < nrows; row++) {
        Py_ssize_t filled = 0;
        uint8_t *dst = out ? out + row * width : NULL;

        if (rr->row_offsets && i64vec_push(rr->row_offsets, pos) < 0) {
            goto nomem;
        }
        while (filled < width) {
            Py_ssize_t count, take;
            int n;

            if (pos >= size) {
                goto truncated;
            }
            n = (int8_t)data[pos];
            if (n == -128) {
                if (rr->noops && i64vec_push(rr->noops, pos) < 0) {
                    goto nomem;
                }
                pos += 1;
                continue;
            }
            if (n >= 0) {
                count = n + 1;
                if (count > size - pos - 1) {
                    goto truncated; /* the literal runs past the data */
                }
            }
            else {
                count = 1 - n;
                if (size - pos < 2) {
                    goto truncated; /* the run has no value byte */
                }
            }
            take = count;
            if (count > width - filled) {
                take = width - filled;
                if (rr->overruns &&
                    (i64vec_push(rr->overruns, row) < 0 ||
                     i64vec_push(rr->overruns, pos) < 0 ||
                     i64vec_push(rr->overruns, count - take) < 0)) {
                    goto nomem;
                }
            }
            if (dst) {
                if (n >= 0) {
                    memcpy(dst + filled, data + pos + 1, (size_t)take);
                }
                else {
                    memset(dst + filled, data[pos + 1], (size_t)take);
                }
            }
            filled += take;
            rr->produced += take;
            pos += n >= 0 ? count + 1 : 2;
        }
    }
    rr->consumed = pos;
    rr->rows_complete = nrows;
    return;

truncated:
    rr->truncated_offset = pos;
    rr->consumed = size;
    rr->rows_complete = row;
    if (out) {
        /* Completed rows hold width bytes each, so the bytes produced so far
           are exactly out[0:produced]; the missing ones read as zero. */
        memset(out + rr->produced, 0, (size_t)(nrows * width - rr->produced));
    }
    return;

nomem:
    rr->nomem = 1;
}

/* ------------------------------------------------------------------ */
/* The continuous-stream reading (AVA301's fix condition).             */
/*                                                                     */
/* The whole chunk is read as one packet stream, ignoring row          */
/* boundaries and skipping -128.  It is exact when it ends on the last */
/* byte of the data with exactly `total` bytes produced; it stops as   */
/* soon as it cannot be.  out (may be NULL) receives the bytes.        */

static int
read_stream(const uint8_t *data, Py_ssize_t size, Py_ssize_t total, uint8_t *out)
{
    Py_ssize_t pos = 0;
    Py_ssize_t produced = 0;

    while (pos < size) {
        Py_ssize_t count;
        int n = (int8_t)data[pos];

        if (n == -128) {
            pos += 1;
            continue;
        }
        if (n >= 0) {
            count = n + 1;
            if (count > size - pos - 1 || count > total - produced) {
                return 0;
            }
            if (out) {
                memcpy(out + produced, data + pos + 1, (size_t)count);
            }
            pos += count + 1;
        }
        else {
            count = 1 - n;
            if (size - pos < 2 || count > total - produced) {
                return 0;
            }
            if (out) {
                memset(out + produced, data[pos + 1], (size_t)count);
            }
            pos += 2;
        }
        produced += count;
    }
    return produced == total;
}

/* ------------------------------------------------------------------ */
/* The canonical encoder (R14).                                        */
/*                                                                     */
/* cost[i] is the length of the shortest encoding of row[i:] (cost[n]  */
/* = 0), computed from the end.  A run of k equal bytes costs 2 (k in  */
/* 2..128), a literal of L bytes costs L + 1 (L in 1..128).  cost is   */
/* non-increasing in i, so of the runs starting at i only the longest  */
/* (k = min(equal bytes available, 128)) needs trying; the best        */
/* literal is min over j in [i+1, i+128] of cost[j] + j, minus i, plus */
/* 1: a sliding-window minimum kept in a monotone deque.               */
/*                                                                     */
/* Tie-break: of all shortest encodings, the one whose sequence of     */
/* packet lengths is lexicographically greatest, i.e. at each position */
/* the longest packet that still leads to the optimum.  A run and a    */
/* literal of the same length cannot both be optimal (the run is       */
/* cheaper), so this fixes the output completely.  The deque keeps the */
/* largest j among equal minima, which is the longest literal.         */
/*                                                                     */
/* choice[i] (when not NULL) is the first packet chosen at i: L > 0 for */
/* a literal, -k for a run.                                            */

#define DEQUE_SIZE 256 /* power of two above the 128-wide window */

static Py_ssize_t
plan_row(const uint8_t *row, Py_ssize_t n, Py_ssize_t *cost, int16_t *choice)
{
    Py_ssize_t deque[DEQUE_SIZE];
    size_t head = 0, tail = 0; /* live entries are deque[head..tail) mod size */
    Py_ssize_t run = 0;        /* equal bytes starting at i */
    Py_ssize_t i;

    cost[n] = 0;
    for (i = n - 1; i >= 0; i--) {
        Py_ssize_t j = i + 1;
        Py_ssize_t key = cost[j] + j;
        Py_ssize_t literal_len, literal_cost, best;
        int16_t pick;

        run = (j < n && row[i] == row[j]) ? run + 1 : 1;

        /* window of literal ends: j in [i+1, i+128] */
        while (tail != head) {
            Py_ssize_t back = deque[(tail - 1) & (DEQUE_SIZE - 1)];
            if (cost[back] + back <= key) {
                break; /* strict pop: an equal older entry (larger j) stays first */
            }
            tail--;
        }
        deque[tail++ & (DEQUE_SIZE - 1)] = j;
        if (deque[head & (DEQUE_SIZE - 1)] > i + MAX_PACKET) {
            head++;
        }
        j = deque[head & (DEQUE_SIZE - 1)];
        literal_len = j - i;
        literal_cost = cost[j] + j - i + 1;

        best = literal_cost;
        pick = (int16_t)literal_len;
        if (run >= 2) {
            Py_ssize_t k = run < MAX_PACKET ? run : MAX_PACKET;
            Py_ssize_t run_cost = cost[i + k] + 2;
            if (run_cost < literal_cost || (run_cost == literal_cost && k > literal_len)) {
                best = run_cost;
                pick = (int16_t)-k;
            }
        }
        cost[i] = best;
        if (choice) {
            choice[i] = pick;
        }
    }
    return cost[0];
}

/* Write the planned packets of row to out; returns the bytes written. */
static Py_ssize_t
emit_row(const uint8_t *row, Py_ssize_t n, const int16_t *choice, uint8_t *out)
{
    Py_ssize_t i = 0, o = 0;

    while (i < n) {
        int c = choice[i];
        if (c > 0) {
            out[o++] = (uint8_t)(c - 1);
            memcpy(out + o, row + i, (size_t)c);
            o += c;
            i += c;
        }
        else {
            out[o++] = (uint8_t)(int8_t)(1 + c); /* 1 - k: -1 .. -127, never -128 */
            out[o++] = row[i];
            i -= c;
        }
    }
    return o;
}


/* ------------------------------------------------------------------ */
/* The shortest size without planning, when two cheap bounds meet.    */
/*                                                                     */
/* One pass over the maximal runs of a row gives a lower bound of any  */
/* packing and the size of one valid packing; when they are equal that */
/* is the shortest size (R14) and the planner is not needed.  Flat     */
/* rows, noise and rows of pairs meet; others are planned.             */
/*                                                                     */
/* Lower bound: a packing costs its literal bytes, one control byte    */
/* per literal packet and 2 per run packet.  A byte unlike both        */
/* neighbours is literal (1 each, and at least ceil(S / 128) literal   */
/* packets for S such bytes); a maximal run of l >= 2 bytes costs at   */
/* least the cheapest mix of t literal bytes and run packets over the  */
/* rest: 2 ceil(l / 128), or 2 floor(l / 128) + 1 when l = 1 mod 128.   */
/* Valid packing: runs of 3 or more (and pairs outside a literal) as   */
/* run packets of at most 128, everything else in literals.            */

static Py_ssize_t
literal_size(Py_ssize_t length)
{
    return length + (length + MAX_PACKET - 1) / MAX_PACKET;
}

static Py_ssize_t
run_size(Py_ssize_t length)
{
    return 2 * ((length + MAX_PACKET - 1) / MAX_PACKET);
}

/* The shortest packed size of row, or -1 when the bounds do not meet. */
static Py_ssize_t
quick_size(const uint8_t *row, Py_ssize_t n)
{
    Py_ssize_t single = 0, lower = 0; /* bytes unlike both neighbours; the runs' part of the bound */
    Py_ssize_t packed = 0, literal = 0; /* the valid packing so far; its open literal */
    Py_ssize_t i = 0;

    while (i < n) {
        Py_ssize_t j = i + 1, length;
        while (j < n && row[j] == row[i]) {
            j++;
        }
        length = j - i;
        if (length == 1) {
            single++;
            literal++;
        }
        else {
            lower += length % MAX_PACKET == 1 ? 2 * (length / MAX_PACKET) + 1 : run_size(length);
            if (length == 2 && literal > 0) {
                literal += 2;
            }
            else {
                packed += (literal ? literal_size(literal) : 0) + run_size(length);
                literal = 0;
            }
        }
        i = j;
    }
    packed += literal ? literal_size(literal) : 0;
    lower += single ? literal_size(single) : 0;
    return packed == lower ? packed : -1;
}

/* ------------------------------------------------------------------ */
/* Repeated rows.                                                      */
/*                                                                     */
/* Channel rows interleave (row y of channel c is plane row 4y + c), so */
/* in flat areas and vertical gradients a row often equals one of the  */
/* REUSE_ROWS rows before it.  Its canonical encoding is then the one  */
/* already written: copied instead of planned again.                   */

#define REUSE_ROWS 4

/* The most recent of the REUSE_ROWS rows before row r equal to it, or -1. */
static Py_ssize_t
same_row_before(const uint8_t *rows, Py_ssize_t width, Py_ssize_t r)
{
    const uint8_t *row = rows + r * width;
    Py_ssize_t back;

    for (back = 1; back <= REUSE_ROWS && back <= r; back++) {
        const uint8_t *earlier = row - back * width;
        if (earlier[0] == row[0] && memcmp(earlier, row, (size_t)width) == 0) {
            return r - back;
        }
    }
    return -1;
}

/* ------------------------------------------------------------------ */
/* Python entry points.                                                */

PyDoc_STRVAR(scan_doc,
"scan(data, width, height) -> (row_offsets, overruns, noops, consumed,\n"
"    rows_complete, truncated_offset, produced, stream_exact)\n\n"
"Validate a texture chunk by the per-row reading without decoding it.\n"
"row_offsets, overruns (flat triples) and noops are native-endian int64\n"
"arrays as bytes; truncated_offset is None when the data is complete;\n"
"stream_exact is only computed when there are overruns (else False).");

static PyObject *
packbits_scan(PyObject *module, PyObject *args)
{
    Py_buffer data;
    Py_ssize_t width, height;
    i64vec row_offsets = {0}, overruns = {0}, noops = {0};
    row_reading rr = {0};
    int stream_exact = 0;
    PyObject *result = NULL;

    if (!PyArg_ParseTuple(args, "y*nn:scan", &data, &width, &height)) {
        return NULL;
    }
    if (check_dims(width, height) < 0) {
        goto done;
    }
    rr.row_offsets = &row_offsets;
    rr.overruns = &overruns;
    rr.noops = &noops;

    Py_BEGIN_ALLOW_THREADS
    read_rows(data.buf, data.len, width, 4 * height, NULL, &rr);
    if (!rr.nomem && overruns.len > 0) {
        Py_ssize_t total = pixel_bytes(width, height);
        /* a texture too large to address cannot come from real data */
        stream_exact = total >= 0 && read_stream(data.buf, data.len, total, NULL);
    }
    Py_END_ALLOW_THREADS

    if (rr.nomem) {
        PyErr_NoMemory();
        goto done;
    }
    result = Py_BuildValue(
        "(NNNnnNnO)",
        i64vec_to_bytes(&row_offsets),
        i64vec_to_bytes(&overruns),
        i64vec_to_bytes(&noops),
        rr.consumed,
        rr.rows_complete,
        rr.truncated_offset < 0 ? Py_NewRef(Py_None) : PyLong_FromSsize_t(rr.truncated_offset),
        rr.produced,
        stream_exact ? Py_True : Py_False);

done:
    PyMem_RawFree(row_offsets.items);
    PyMem_RawFree(overruns.items);
    PyMem_RawFree(noops.items);
    PyBuffer_Release(&data);
    return result;
}

PyDoc_STRVAR(decode_rows_doc,
"decode_rows(data, width, height, out) -> None\n\n"
"Decode by the per-row reading into out (writable, 4 * width * height\n"
"bytes): overrunning packets are clipped at their row end, no-ops skipped,\n"
"missing bytes zero, slack ignored.");

static PyObject *
packbits_decode_rows(PyObject *module, PyObject *args)
{
    Py_buffer data, out;
    Py_ssize_t width, height;
    row_reading rr = {0};
    PyObject *result = NULL;

    if (!PyArg_ParseTuple(args, "y*nnw*:decode_rows", &data, &width, &height, &out)) {
        return NULL;
    }
    if (check_dims(width, height) < 0 || check_out(&out, width, height) < 0) {
        goto done;
    }
    Py_BEGIN_ALLOW_THREADS
    read_rows(data.buf, data.len, width, 4 * height, out.buf, &rr);
    Py_END_ALLOW_THREADS
    result = Py_NewRef(Py_None);

done:
    PyBuffer_Release(&out);
    PyBuffer_Release(&data);
    return result;
}

PyDoc_STRVAR(decode_stream_doc,
"decode_stream(data, width, height, out) -> bool\n\n"
"Decode the chunk as one continuous packet stream into out (writable,\n"
"4 * width * height bytes). True when it yields exactly that many bytes and\n"
"consumes all the data; out is then the image, otherwise out is garbage.");

static PyObject *
packbits_decode_stream(PyObject *module, PyObject *args)
{
    Py_buffer data, out;
    Py_ssize_t width, height;
    int exact;
    PyObject *result = NULL;

    if (!PyArg_ParseTuple(args, "y*nnw*:decode_stream", &data, &width, &height, &out)) {
        return NULL;
    }
    if (check_dims(width, height) < 0 || check_out(&out, width, height) < 0) {
        goto done;
    }
    Py_BEGIN_ALLOW_THREADS
    exact = read_stream(data.buf, data.len, out.len, out.buf);
    Py_END_ALLOW_THREADS
    result = Py_NewRef(exact ? Py_True : Py_False);

done:
    PyBuffer_Release(&out);
    PyBuffer_Release(&data);
    return result;
}

/* Check that planes holds nrows rows of width bytes; 0 on success. */
static int
check_planes(const Py_buffer *planes, Py_ssize_t width, Py_ssize_t nrows)
{
    if (width < 0 || nrows < 0) {
        PyErr_Format(PyExc_ValueError,
                     "row width and count must be >= 0, got %zd and %zd", width, nrows);
        return -1;
    }
    if (width > 0 && nrows > PY_SSIZE_T_MAX / width) {
        PyErr_Format(PyExc_ValueError, "%zd rows of %zd bytes do not fit in memory",
                     nrows, width);
        return -1;
    }
    if (planes->len != width * nrows) {
        PyErr_Format(PyExc_ValueError,
                     "buffer holds %zd bytes, %zd rows of %zd bytes need %zd",
                     planes->len, nrows, width, width * nrows);
        return -1;
    }
    return 0;
}

PyDoc_STRVAR(encode_rows_doc,
"encode_rows(planes, width, nrows) -> bytes\n\n"
"The canonical (R14) encoding of nrows channel rows of width bytes each,\n"
"row by row: for every row the shortest PackBits encoding, no -128, ties\n"
"broken towards the lexicographically greatest sequence of packet lengths.");

static PyObject *
packbits_encode_rows(PyObject *module, PyObject *args)
{
    Py_buffer planes;
    Py_ssize_t width, nrows, row_bound, written = 0;
    Py_ssize_t *cost = NULL;
    int16_t *choice = NULL;
    PyObject *result = NULL;

    if (!PyArg_ParseTuple(args, "y*nn:encode_rows", &planes, &width, &nrows)) {
        return NULL;
    }
    if (check_planes(&planes, width, nrows) < 0) {
        goto done;
    }
    if (width == 0 || nrows == 0) {
        /* Nothing to encode; a width near PY_SSIZE_T_MAX with no rows must not reach the bound. */
        result = PyBytes_FromStringAndSize(NULL, 0);
        goto done;
    }
    /* All-literal packing bounds the shortest one: width + ceil(width / 128). */
    row_bound = width / MAX_PACKET + (width % MAX_PACKET != 0);
    if (width > PY_SSIZE_T_MAX - row_bound || nrows > PY_SSIZE_T_MAX / (width + row_bound)) {
        PyErr_NoMemory();
        goto done;
    }
    row_bound += width;
    result = PyBytes_FromStringAndSize(NULL, row_bound * nrows);
    if (result == NULL) {
        goto done;
    }
    cost = PyMem_RawMalloc((size_t)(width + 1) * sizeof(Py_ssize_t));
    choice = PyMem_RawMalloc((size_t)(width + 1) * sizeof(int16_t));
    if (cost == NULL || choice == NULL) {
        Py_CLEAR(result);
        PyErr_NoMemory();
        goto done;
    }
    {
        const uint8_t *rows = planes.buf;
        uint8_t *out = (uint8_t *)PyBytes_AS_STRING(result);
        Py_ssize_t start[REUSE_ROWS], length[REUSE_ROWS]; /* output of row r at r % REUSE_ROWS */
        Py_ssize_t r;

        Py_BEGIN_ALLOW_THREADS
        for (r = 0; r < nrows; r++) {
            const uint8_t *row = rows + r * width;
            Py_ssize_t same = same_row_before(rows, width, r);
            Py_ssize_t size;

            if (same >= 0) {
                size = length[same % REUSE_ROWS];
                memcpy(out + written, out + start[same % REUSE_ROWS], (size_t)size);
            }
            else {
                plan_row(row, width, cost, choice);
                size = emit_row(row, width, choice, out + written);
            }
            start[r % REUSE_ROWS] = written;
            length[r % REUSE_ROWS] = size;
            written += size;
        }
        Py_END_ALLOW_THREADS
    }

done:
    if (result != NULL && _PyBytes_Resize(&result, written) < 0) {
        result = NULL;
    }
    PyMem_RawFree(cost);
    PyMem_RawFree(choice);
    PyBuffer_Release(&planes);
    return result;
}

PyDoc_STRVAR(encoded_size_doc,
"encoded_size(planes, width, nrows) -> int\n\n"
"len(encode_rows(planes, width, nrows)), without building the bytes.");

static PyObject *
packbits_encoded_size(PyObject *module, PyObject *args)
{
    Py_buffer planes;
    Py_ssize_t width, nrows, total = 0;
    Py_ssize_t *cost = NULL;
    PyObject *result = NULL;

    if (!PyArg_ParseTuple(args, "y*nn:encoded_size", &planes, &width, &nrows)) {
        return NULL;
    }
    if (check_planes(&planes, width, nrows) < 0) {
        goto done;
    }
    if (width > 0 && nrows > 0) {
        const uint8_t *rows = planes.buf;
        Py_ssize_t r;

        cost = PyMem_RawMalloc((size_t)(width + 1) * sizeof(Py_ssize_t));
        if (cost == NULL) {
            PyErr_NoMemory();
            goto done;
        }
        /* total <= nrows * (width + ceil(width / 128)) <= 2 * planes.len */
        Py_ssize_t length[REUSE_ROWS]; /* encoded size of row r at r % REUSE_ROWS */

        Py_BEGIN_ALLOW_THREADS
        for (r = 0; r < nrows; r++) {
            Py_ssize_t same = same_row_before(rows, width, r);
            Py_ssize_t size = same >= 0 ? length[same % REUSE_ROWS] : quick_size(rows + r * width, width);

            if (size < 0) {
                size = plan_row(rows + r * width, width, cost, NULL);
            }

            length[r % REUSE_ROWS] = size;
            total += size;
        }
        Py_END_ALLOW_THREADS
    }
    result = PyLong_FromSsize_t(total);

done:
    PyMem_RawFree(cost);
    PyBuffer_Release(&planes);
    return result;
}

static PyMethodDef packbits_methods[] = {
    {"scan", packbits_scan, METH_VARARGS, scan_doc},
    {"decode_rows", packbits_decode_rows, METH_VARARGS, decode_rows_doc},
    {"decode_stream", packbits_decode_stream, METH_VARARGS, decode_stream_doc},
    {"encode_rows", packbits_encode_rows, METH_VARARGS, encode_rows_doc},
    {"encoded_size", packbits_encoded_size, METH_VARARGS, encoded_size_doc},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef packbits_module = {
    PyModuleDef_HEAD_INIT,
    .m_name = "avalint.format.codec._packbits",
    .m_doc = "Native PackBits kernels for avalint.format.codec.rle (AVA v1 R10-R12, R14).",
    .m_size = 0,
    .m_methods = packbits_methods,
};

PyMODINIT_FUNC
PyInit__packbits(void)
{
    return PyModuleDef_Init(&packbits_module);
}
