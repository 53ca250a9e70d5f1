"""The backbone policies ``vtb train-backbone --policy`` trains: lerobot's own, sized for a CPU."""
