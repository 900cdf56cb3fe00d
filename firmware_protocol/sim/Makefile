# Simulation harness: the jacket firmware on a simulated ATmega328P (simavr), UART0 on a pty.
#
#   make              build $(BUILD)/jacket_sim (and the firmware it runs)
#   make run          build both, run the firmware; prints the pty path and pin-change JSON lines
#
# Needs libsimavr-dev, libelf-dev and pkg-config (Debian/Ubuntu: apt-get install simavr
# libsimavr-dev libelf-dev pkg-config).

BUILD ?= build
FIRMWARE = ../firmware
CC ?= cc
# simavr headers include each other unqualified ("sim_irq.h"): the include root goes on the path.
CFLAGS ?= -O2 -g -Wall -Wextra -Werror
SIMAVR_CFLAGS := -I/usr/include/simavr $(shell pkg-config --cflags simavr 2>/dev/null)
SIMAVR_LIBS := $(shell pkg-config --libs simavr 2>/dev/null || echo -lsimavr) -lelf -lutil

.PHONY: all run firmware clean

all: $(BUILD)/jacket_sim

$(BUILD)/jacket_sim: jacket_sim.c $(FIRMWARE)/config.h Makefile
	@mkdir -p $(BUILD)
	$(CC) $(CFLAGS) -std=gnu11 $(SIMAVR_CFLAGS) -I$(FIRMWARE) $< -o $@ $(SIMAVR_LIBS)

firmware:
	$(MAKE) -C $(FIRMWARE)

run: $(BUILD)/jacket_sim firmware
	$(BUILD)/jacket_sim $(FIRMWARE)/build/jacket.elf

clean:
	rm -rf $(BUILD)
