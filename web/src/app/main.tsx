import { createRoot } from 'react-dom/client';
import { App } from './App';
import '../ui/styles.css';

// No StrictMode: its double-mounted effects would start and dispose the tracking worker twice.
createRoot(document.getElementById('root')!).render(<App />);
