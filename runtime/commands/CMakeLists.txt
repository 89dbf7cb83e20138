# runtime/commands/: the runtime's elementary commands behind the VM's
# command interface (movement, define and action commands), reaching the
# robot only through the HAL. RegisterRuntimeCommands fills a CommandRegistry.
file(GLOB ILMR_COMMANDS_SOURCES CONFIGURE_DEPENDS *.cpp)
add_library(ilmr_commands STATIC ${ILMR_COMMANDS_SOURCES})
target_link_libraries(ilmr_commands PUBLIC ilmr_vm ilmr_runtime ilmr_hal PRIVATE fmt::fmt)
