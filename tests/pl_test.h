/* pl_test.h - cmocka and a one-line main() for the test programs.
 *
 *     PL_TEST_MAIN(group_setup, group_teardown, test_a, test_b, ...)
 *
 * defines main(), which runs test_a, test_b, ... in that order as one cmocka
 * group (set-up and tear-down may be NULL) and returns the number that
 * failed. Each test is named by its function, as cmocka_unit_test names it.
 * PL_TEST_RUN(group_setup, group_teardown, test_a, ...) is the same run as an
 * expression, for a main() that does more around it; PL_TEST_LIST(t, cap,
 * test_a, ...) only fills t[0..] (at most cap) and returns how many, for a
 * main() that adds cases of its own.
 *
 *     PL_TEST_MAIN_TABLE(group_setup, group_teardown, fn, rows, test_a, ...)
 *
 * runs fn once per row of the static table rows first, each run a test named
 * by its row (a row opens with its name, a const char *) with the row as its
 * initial *state, then test_a, ... (PL_TEST_TABLE fills t[0..] so). */
#ifndef PL_TESTS_PL_TEST_H
#define PL_TESTS_PL_TEST_H

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

/* Tests a program may list, and the bytes of their names. */
enum { PL_TEST_MAX = 160, PL_TEST_NAME_BYTES = 8192 };

/* t[0..] from fns (NULL-terminated) and names, fns' names as the
 * preprocessor spelled them ("test_a, test_b"); returns how many. A list
 * longer than cap or PL_TEST_NAME_BYTES, or names that do not match fns one
 * for one, is this header's misuse: it says so and exits. */
static inline size_t pl_test_list(struct CMUnitTest *t, size_t cap, const char *names,
                                  const CMUnitTestFunction *fns)
{
    static char buf[PL_TEST_NAME_BYTES]; /* the names, each NUL-terminated */
    static size_t used;
    size_t n = 0;
    const char *p = names;
    for (; fns[n]; n++) {
        while (*p == ' ')
            p++;
        size_t len = strcspn(p, ", ");
        if (n >= cap || len == 0 || used + len + 1 > sizeof buf) {
            fprintf(stderr, "pl_test.h: cannot list test %zu of \"%s\" (at most %zu, %zu name bytes)\n", n + 1,
                    names, cap, sizeof buf);
            exit(1);
        }
        memcpy(buf + used, p, len);
        buf[used + len] = '\0';
        t[n] = (struct CMUnitTest){buf + used, fns[n], NULL, NULL, NULL};
        used += len + 1;
        p += len;
        while (*p == ' ')
            p++;
        if (*p == ',')
            p++;
    }
    if (*p != '\0') {
        fprintf(stderr, "pl_test.h: names \"%s\" do not match the %zu tests\n", names, n);
        exit(1);
    }
    return n;
}

/* Runs the tests fns (NULL-terminated, named by names as for pl_test_list)
 * as the cmocka group "tests"; returns the number that failed. */
static inline int pl_test_run(const char *names, const CMUnitTestFunction *fns, CMFixtureFunction setup,
                              CMFixtureFunction teardown)
{
    static struct CMUnitTest t[PL_TEST_MAX];
    size_t n = pl_test_list(t, PL_TEST_MAX, names, fns);
    return _cmocka_run_group_tests("tests", t, n, setup, teardown);
}

/* t[0..n) from the n rows of size bytes at rows (each opening with its name,
 * a const char *): fn once per row, named by it, with the row as its initial
 * *state. Returns n; more than cap rows is this header's misuse, as above. */
static inline size_t pl_test_table(struct CMUnitTest *t, size_t cap, CMUnitTestFunction fn, const void *rows, size_t n,
                                   size_t size)
{
    if (n > cap) {
        fprintf(stderr, "pl_test.h: %zu table rows, at most %zu\n", n, cap);
        exit(1);
    }
    for (size_t k = 0; k < n; k++) {
        const void *row = (const char *)rows + k * size;
        t[k] = (struct CMUnitTest){*(const char *const *)row, fn, NULL, NULL, (void *)(uintptr_t)row};
    }
    return n;
}

#define PL_TEST_FNS(...) ((const CMUnitTestFunction[]){__VA_ARGS__, NULL})
#define PL_TEST_LIST(t, cap, ...) pl_test_list((t), (cap), #__VA_ARGS__, PL_TEST_FNS(__VA_ARGS__))
#define PL_TEST_RUN(setup, teardown, ...) pl_test_run(#__VA_ARGS__, PL_TEST_FNS(__VA_ARGS__), (setup), (teardown))
#define PL_TEST_TABLE(t, cap, fn, rows)                                                                             \
    pl_test_table((t), (cap), (fn), (rows), sizeof(rows) / sizeof((rows)[0]), sizeof((rows)[0]))
#define PL_TEST_MAIN_TABLE(setup, teardown, fn, rows, ...)                                                          \
    int main(void)                                                                                                  \
    {                                                                                                               \
        static struct CMUnitTest t_[PL_TEST_MAX];                                                                   \
        size_t n_ = PL_TEST_TABLE(t_, PL_TEST_MAX, fn, rows);                                                       \
        n_ += PL_TEST_LIST(t_ + n_, PL_TEST_MAX - n_, __VA_ARGS__);                                                 \
        return _cmocka_run_group_tests("tests", t_, n_, (setup), (teardown));                                       \
    }
#define PL_TEST_MAIN(setup, teardown, ...)                                                                          \
    int main(void)                                                                                                  \
    {                                                                                                               \
        return PL_TEST_RUN(setup, teardown, __VA_ARGS__);                                                           \
    }

#endif
