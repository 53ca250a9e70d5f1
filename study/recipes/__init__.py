"""Collection recipes that aim to teach contact: disturbed demonstrations, expert labels on the
policy's own states, and more demonstrations; what each costs in operator time."""
