/* The FMI 2.0 logger is variadic (printf-style); Rust gets the formatted text. */
#include <stdarg.h>
#include <stdio.h>

extern void fsid_fmi_log(void *env, const char *instance, int status, const char *category, const char *message);

void fsid_fmi_logger(void *env, const char *instance, int status, const char *category, const char *message, ...) {
    char text[2048];
    va_list args;
    va_start(args, message);
    vsnprintf(text, sizeof text, message ? message : "", args);
    va_end(args);
    fsid_fmi_log(env, instance, status, category, text);
}
