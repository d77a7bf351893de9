/* The fmi2CallbackLogger handed to FMUs: formats the variadic message and passes the text
   to Rust (optimiser_fmu_log in logger.rs). */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

typedef void *fmi2ComponentEnvironment;
typedef const char *fmi2String;
typedef int fmi2Status;

extern void optimiser_fmu_log(fmi2ComponentEnvironment env, fmi2String instance,
                              fmi2Status status, fmi2String category, fmi2String message);

void optimiser_fmu_logger(fmi2ComponentEnvironment env, fmi2String instance,
                          fmi2Status status, fmi2String category, fmi2String message, ...) {
  char small[512];
  va_list args;
  if (message == NULL) message = "(NULL message)";
  va_start(args, message);
  int n = vsnprintf(small, sizeof small, message, args);
  va_end(args);
  if (n < 0) {
    optimiser_fmu_log(env, instance, status, category, message);
  } else if ((size_t)n < sizeof small) {
    optimiser_fmu_log(env, instance, status, category, small);
  } else {
    char *big = malloc((size_t)n + 1);
    if (big == NULL) {
      optimiser_fmu_log(env, instance, status, category, small);
      return;
    }
    va_start(args, message);
    vsnprintf(big, (size_t)n + 1, message, args);
    va_end(args);
    optimiser_fmu_log(env, instance, status, category, big);
    free(big);
  }
}
