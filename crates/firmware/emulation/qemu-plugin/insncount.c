/*
 * insncount: a QEMU TCG plugin that counts the guest instructions executed between
 * two marker addresses, once per begin/end pair.
 *
 *   qemu-system-arm ... -plugin libinsncount.so,begin=0xADDR,end=0xADDR[,out=FILE]
 *
 * begin/end are the entry addresses of the marker functions (pil_probe_begin and
 * pil_probe_end in the PIL image; Thumb bit ignored). For each pair it counts the
 * instructions from the first instruction of the begin marker (inclusive) to the
 * first instruction of the end marker (exclusive); the fixed part of that (the
 * markers' own bodies and calls) is removed on the host by calibration. With out=FILE
 * each pair's count is written to FILE, one decimal number per line, in execution
 * order. At exit a summary line goes to QEMU's log (stderr):
 *
 *   insncount: pairs=N min=A max=B sum=S unmatched=U
 *
 * unmatched counts a begin without an end before the next begin, or an end without a
 * begin; a clean run has 0. Single vCPU only: -icount (which the PIL runs use) runs
 * TCG single-threaded, so the plain counters below are never raced.
 */
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "qemu_plugin_api.h"

QEMU_PLUGIN_EXPORT int qemu_plugin_version = QEMU_PLUGIN_VERSION;

static uint64_t executed; /* bumped inline before every guest instruction */
static uint64_t begin_addr, end_addr;
static int in_window;
static uint64_t window_start;
static uint64_t pairs, min_count = UINT64_MAX, max_count, sum_count, unmatched;
static FILE *out;

static void on_begin(unsigned int vcpu, void *userdata)
{
    (void)vcpu;
    (void)userdata;
    if (in_window) {
        unmatched++;
    }
    in_window = 1;
    window_start = executed;
}

static void on_end(unsigned int vcpu, void *userdata)
{
    (void)vcpu;
    (void)userdata;
    if (!in_window) {
        unmatched++;
        return;
    }
    in_window = 0;
    uint64_t n = executed - window_start;
    pairs++;
    sum_count += n;
    if (n < min_count) {
        min_count = n;
    }
    if (n > max_count) {
        max_count = n;
    }
    if (out) {
        fprintf(out, "%" PRIu64 "\n", n);
    }
}

static void on_translate(qemu_plugin_id_t id, struct qemu_plugin_tb *tb)
{
    (void)id;
    size_t n = qemu_plugin_tb_n_insns(tb);
    for (size_t i = 0; i < n; i++) {
        struct qemu_plugin_insn *insn = qemu_plugin_tb_get_insn(tb, i);
        uint64_t pc = qemu_plugin_insn_vaddr(insn);
        /* Same registration order at both markers, so both see the counter in the
         * same state relative to their own instruction. */
        qemu_plugin_register_vcpu_insn_exec_inline(insn, QEMU_PLUGIN_INLINE_ADD_U64,
                                                   &executed, 1);
        if (pc == begin_addr) {
            qemu_plugin_register_vcpu_insn_exec_cb(insn, on_begin,
                                                   QEMU_PLUGIN_CB_NO_REGS, NULL);
        } else if (pc == end_addr) {
            qemu_plugin_register_vcpu_insn_exec_cb(insn, on_end,
                                                   QEMU_PLUGIN_CB_NO_REGS, NULL);
        }
    }
}

static void on_exit_summary(qemu_plugin_id_t id, void *userdata)
{
    (void)id;
    (void)userdata;
    char line[200];
    snprintf(line, sizeof line,
             "insncount: pairs=%" PRIu64 " min=%" PRIu64 " max=%" PRIu64
             " sum=%" PRIu64 " unmatched=%" PRIu64 "\n",
             pairs, pairs ? min_count : 0, max_count, sum_count,
             unmatched + (uint64_t)in_window);
    qemu_plugin_outs(line);
    if (out) {
        fclose(out);
        out = NULL;
    }
}

/* Parses "0x..." (or decimal) into *value; returns 0 on success. */
static int parse_addr(const char *text, uint64_t *value)
{
    char *end = NULL;
    unsigned long long v = strtoull(text, &end, 0);
    if (end == text || *end != '\0') {
        return -1;
    }
    *value = (uint64_t)v & ~(uint64_t)1; /* drop the Thumb bit of a symbol value */
    return 0;
}

QEMU_PLUGIN_EXPORT int qemu_plugin_install(qemu_plugin_id_t id, const qemu_info_t *info,
                                           int argc, char **argv)
{
    (void)info;
    int have_begin = 0, have_end = 0;
    for (int i = 0; i < argc; i++) {
        const char *arg = argv[i];
        if (strncmp(arg, "begin=", 6) == 0 && parse_addr(arg + 6, &begin_addr) == 0) {
            have_begin = 1;
        } else if (strncmp(arg, "end=", 4) == 0 && parse_addr(arg + 4, &end_addr) == 0) {
            have_end = 1;
        } else if (strncmp(arg, "out=", 4) == 0 && !out) {
            out = fopen(arg + 4, "w");
            if (!out) {
                fprintf(stderr, "insncount: cannot create %s\n", arg + 4);
                return -1;
            }
        } else {
            fprintf(stderr, "insncount: bad argument `%s` (want begin=ADDR end=ADDR [out=FILE])\n",
                    arg);
            return -1;
        }
    }
    if (!have_begin || !have_end || begin_addr == end_addr) {
        fprintf(stderr, "insncount: need distinct begin=ADDR and end=ADDR\n");
        return -1;
    }
    qemu_plugin_register_vcpu_tb_trans_cb(id, on_translate);
    qemu_plugin_register_atexit_cb(id, on_exit_summary, NULL);
    return 0;
}
