# hapticchat jacket firmware for the ATmega328P at 16 MHz (Arduino Uno / Nano).
#
#   make                      build $(BUILD)/jacket.elf and $(BUILD)/jacket.hex, print avr-size
#   make flash PORT=/dev/ttyACM0   flash through the Arduino bootloader with avrdude
#   make host                 build $(BUILD)/host/libjacket_host.so: protocol.c + device.c on the
#                             host, for the tests against firmware_protocol/vectors/
#   make VARIANT=hang         test build: a frame of type 0xF hangs the main loop (watchdog test)
#   make CONFIG="-DJK_MAX_ACTIVE=6"   override any value of config.h
#   make clean

MCU      ?= atmega328p
F_CPU    ?= 16000000UL
PORT     ?= /dev/ttyACM0
# Uno: optiboot at 115200 (programmer "arduino"); old Nano bootloader: BAUD=57600
BAUD     ?= 115200
PROGRAMMER ?= arduino
VARIANT  ?=
CONFIG   ?=
BUILD    ?= build$(if $(VARIANT),/$(VARIANT),)

CC      = avr-gcc
OBJCOPY = avr-objcopy
SIZE    = avr-size
HOSTCC ?= cc

SRCS = main.c hw.c device.c protocol.c
HDRS = config.h hw.h device.h protocol.h

CFLAGS = -mmcu=$(MCU) -DF_CPU=$(F_CPU) -Os -std=gnu11 -Wall -Wextra -Werror \
         -ffunction-sections -fdata-sections -fshort-enums $(CONFIG)
ifeq ($(VARIANT),hang)
CFLAGS += -DJACKET_TEST_HANG
endif
LDFLAGS = -mmcu=$(MCU) -Wl,--gc-sections

OBJS = $(SRCS:%.c=$(BUILD)/%.o)

.PHONY: all size flash host clean

all: $(BUILD)/jacket.elf $(BUILD)/jacket.hex size

$(BUILD)/%.o: %.c $(HDRS) Makefile | $(BUILD)
	$(CC) $(CFLAGS) -c $< -o $@

$(BUILD)/jacket.elf: $(OBJS)
	$(CC) $(LDFLAGS) $^ -o $@

$(BUILD)/jacket.hex: $(BUILD)/jacket.elf
	$(OBJCOPY) -O ihex -R .eeprom $< $@

size: $(BUILD)/jacket.elf
	$(SIZE) $<
	@$(SIZE) -A $< | awk '$$1==".text"{t=$$2} $$1==".data"{d=$$2} $$1==".bss"{b=$$2} $$1==".noinit"{n=$$2} \
	  END{printf "flash %d B (budget 8192), RAM %d B static (budget 1024)\n", t+d, d+b+n; \
	      if (t+d > 8192 || d+b+n > 1024) {print "over budget"; exit 1}}'

flash: $(BUILD)/jacket.hex
	avrdude -p $(MCU) -c $(PROGRAMMER) -P $(PORT) -b $(BAUD) -D -U flash:w:$<:i

host: $(BUILD)/host/libjacket_host.so

$(BUILD)/host/libjacket_host.so: protocol.c device.c host.c $(HDRS) Makefile
	@mkdir -p $(dir $@)
	$(HOSTCC) -std=c11 -O2 -Wall -Wextra -Werror -fPIC -shared $(CONFIG) protocol.c device.c host.c -o $@

$(BUILD):
	mkdir -p $@

clean:
	rm -rf build
