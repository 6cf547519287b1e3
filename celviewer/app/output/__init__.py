"""What the window writes: screenshots and turntables."""
