/* The variadic logger of the fmi2-cs tests: formats the message with vsnprintf, as an
   importer's logger does, and hands the text to the Rust test code (fmi2cs_test_sink). */
#include <stdarg.h>
#include <stdio.h>

void fmi2cs_test_sink(void *env, const char *name, int status, const char *category, const char *fmt, const char *text);
void fmi2cs_test_logger(void *env, const char *name, int status, const char *category, const char *fmt, ...);

void fmi2cs_test_logger(void *env, const char *name, int status, const char *category, const char *fmt, ...) {
    char text[4096];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(text, sizeof text, fmt, ap);
    va_end(ap);
    fmi2cs_test_sink(env, name, status, category, fmt, text);
}
