// `make teensy MODEL=FILE.fmgm`: the model blob in the image's flash, run from boot and read in place
// by the core (no RAM copy). `.progmem` is the section the Teensy core's linker script keeps in
// flash; `.rodata` would be copied into DTCM at boot.
  .section .progmem.telefmg_model, "a"
  .balign 8
  .global telefmg_builtin_model
telefmg_builtin_model:
  .incbin TELEFMG_MODEL_FILE
  .global telefmg_builtin_model_end
telefmg_builtin_model_end:
