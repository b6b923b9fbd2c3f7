"""TeleFMG's live view (`telefmg view`): a local web page of the band's grid, the link's health, the
model's and the glove's joint angles and the hand, with controls. Uses the driver's public API only."""
